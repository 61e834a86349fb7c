/* The muscle curves as tables (header only, so that the model code inlines it): find the Bezier segment holding x (a short scan), then the
 * equal piece of that segment by one multiplication, and evaluate its quintic (the Hermite
 * interpolant of the exact curve written by the generator) and the quintic's slope. */
#ifndef JAW_CURVES_H
#define JAW_CURVES_H

#include "jaw_model.h"

#if defined(__GNUC__)
#define JM_INLINE static inline __attribute__((always_inline))
#else
#define JM_INLINE static inline
#endif

JM_INLINE void jm_curve_evaluate(const jm_curve *curve, double x, double *value, double *slope)
{
    const jm_segment *segment;
    const double *c;
    double position, t, t2;
    int s = 0, i;
    if (!(x >= curve->x0)) {  /* below, or NaN (which the value carries on) */
        *value = curve->y0 + curve->dydx0 * (x - curve->x0);
        *slope = curve->dydx0;
        return;
    }
    if (x > curve->x1) {
        *value = curve->y1 + curve->dydx1 * (x - curve->x1);
        *slope = curve->dydx1;
        return;
    }
    while (s < curve->segment_count - 1 && x >= curve->segment[s + 1].x_start) s++;
    segment = &curve->segment[s];
    position = (x - segment->x_start) * segment->inverse_spacing;
    i = (int)position;
    if (i > segment->count - 1) i = segment->count - 1;
    if (i < 0) i = 0;
    t = position - i;
    t2 = t * t;
    c = curve->piece[segment->first + i];
    /* Estrin's scheme: shorter dependency chains than Horner's */
    *value = (c[0] + c[1] * t) + t2 * ((c[2] + c[3] * t) + t2 * (c[4] + c[5] * t));
    *slope = ((c[1] + 2.0 * c[2] * t) + t2 * ((3.0 * c[3] + 4.0 * c[4] * t) + t2 * (5.0 * c[5])))
        * segment->inverse_spacing;
}

#endif
