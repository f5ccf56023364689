/* rt_font.h: the built-in 8 x 8 bitmap font (rt_font.c). */
#ifndef RT_FONT_H
#define RT_FONT_H

enum { RT_FONT_FIRST = 32, RT_FONT_COUNT = 95 };

/* Glyph of character RT_FONT_FIRST + i: 8 rows, top first, bit 7 leftmost. */
extern const unsigned char rt_font_glyphs[RT_FONT_COUNT][8];

#endif
