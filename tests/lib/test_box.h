/* test_box.h: the corners and faces of an axis-aligned box, for the scene
 * builders of lib/ (bake_fixture.h, ref_scene.h). */
#ifndef TEST_BOX_H
#define TEST_BOX_H

/* Corner i of [lo, hi]: bit 0 picks x, bit 1 y, bit 2 z (0 lo, 1 hi). */
static inline void test_box_corners(const float lo[3], const float hi[3], float v[8][3])
{
    for (int i = 0; i < 8; i++) {
        v[i][0] = (i & 1) ? hi[0] : lo[0];
        v[i][1] = (i & 2) ? hi[1] : lo[1];
        v[i][2] = (i & 4) ? hi[2] : lo[2];
    }
}

/* faces: -X, +X, -Y, +Y, -Z, +Z with corners counter-clockwise seen from outside */
static const int test_box_face[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

#endif
