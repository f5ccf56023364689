/* corpus_compare RUNTIME.exr REFERENCE.exr: the measures the corpus test
 * (corpus_test.sh) decides on, for one model, as one line of key=value:
 *
 *   lit      share of the runtime frame's pixels with luminance > 1e-4
 *            (the frame is "not black" when it is > 0);
 *   covered  pixels where the runtime or the reference is not black (the
 *            reference's primary rays that miss see black: --background black);
 *   mean_rt, mean_ref  mean luminance over the covered pixels;
 *   ratio    mean_rt / mean_ref;
 *   rel_rmse sqrt(sum |c_rt - c_ref|^2 / sum |c_ref|^2) over the covered
 *            pixels' RGB (the relative RMSE of docs/BENCHMARKS.md, taken over
 *            the frame instead of the metal pixels); a visible emitter
 *            dominates both sums, so this says little about the rest;
 *   srgb_rmse the RMSE over the covered pixels' RGB after the PNG encoding
 *            `burnish render` applies (clamp to [0, 1], sRGB transfer
 *            function): what a user sees, in units of the display range;
 *   srgb_ratio mean sRGB-encoded luminance of the runtime over the reference's.
 *
 * Exit 0 with the line; 2 when an image cannot be read or the sizes differ.
 * Luminance: Rec. 709 weights (bn_luminance_f). */
#include <math.h>
#include <stdio.h>

#include "bn/bn_exr.h"
#include "bn/bn_math.h"

/* The sRGB encoding of a linear value clamped to [0, 1] (IEC 61966-2-1). */
static double srgb(float v)
{
    double c = v > 1.0f ? 1.0 : (v > 0.0f ? (double)v : 0.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: corpus_compare RUNTIME.exr REFERENCE.exr\n");
        return 1;
    }
    bn_image_rgbf a = {0}, b = {0};
    bn_error err = {0};
    if (bn_exr_read_rgb(argv[1], &a, &err) != BN_OK || bn_exr_read_rgb(argv[2], &b, &err) != BN_OK) {
        fprintf(stderr, "corpus_compare: %s\n", err.msg);
        bn_image_rgbf_free(&a);
        bn_image_rgbf_free(&b);
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "corpus_compare: %s is %dx%d, %s is %dx%d\n", argv[1], a.width, a.height, argv[2], b.width,
                b.height);
        bn_image_rgbf_free(&a);
        bn_image_rgbf_free(&b);
        return 2;
    }
    size_t n = (size_t)a.width * (size_t)a.height, lit = 0, covered = 0;
    double sum_rt = 0, sum_ref = 0, d2 = 0, r2 = 0, s2 = 0, srt = 0, sref = 0;
    for (size_t i = 0; i < n; i++) {
        const float *x = a.rgb + 3 * i, *y = b.rgb + 3 * i;
        double lx = bn_luminance_f(x), ly = bn_luminance_f(y);
        if (!(isfinite(lx) && isfinite(ly))) {
            fprintf(stderr, "corpus_compare: pixel %zu is not finite\n", i);
            bn_image_rgbf_free(&a);
            bn_image_rgbf_free(&b);
            return 2;
        }
        lit += lx > 1e-4;
        if (lx <= 0 && ly <= 0)
            continue;
        covered++;
        sum_rt += lx;
        sum_ref += ly;
        for (int k = 0; k < 3; k++) {
            double d = (double)x[k] - (double)y[k];
            d2 += d * d;
            r2 += (double)y[k] * (double)y[k];
            double ex = srgb(x[k]), ey = srgb(y[k]);
            s2 += (ex - ey) * (ex - ey);
        }
        float cx[3] = {(float)srgb(x[0]), (float)srgb(x[1]), (float)srgb(x[2])};
        float cy[3] = {(float)srgb(y[0]), (float)srgb(y[1]), (float)srgb(y[2])};
        srt += bn_luminance_f(cx);
        sref += bn_luminance_f(cy);
    }
    double mrt = covered ? sum_rt / (double)covered : 0, mref = covered ? sum_ref / (double)covered : 0;
    printf("lit=%.4f covered=%zu mean_rt=%.5g mean_ref=%.5g ratio=%.4f rel_rmse=%.4f srgb_rmse=%.4f srgb_ratio=%.4f\n",
           (double)lit / (double)n, covered, mrt, mref, mref > 0 ? mrt / mref : 0.0, r2 > 0 ? sqrt(d2 / r2) : 0.0,
           covered ? sqrt(s2 / (3.0 * (double)covered)) : 0.0, sref > 0 ? srt / sref : 0.0);
    bn_image_rgbf_free(&a);
    bn_image_rgbf_free(&b);
    return 0;
}
