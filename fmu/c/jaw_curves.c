/* Segmented quintic Bezier curves evaluated as OpenSim's SmoothSegmentedFunction does:
 * find the segment holding x, Newton-iterate x(u) = x for the Bezier parameter u (start
 * from a cubic Hermite guess of u(x)), then y = y(u) and dy/dx = y'(u) / x'(u). */
#include <math.h>
#include "jaw_model.h"

#define JM_U_TOLERANCE (2.220446049250313e-16 * 1e2)
#define JM_U_MAX_ITERATIONS 20

static double polynomial(const double c[6], double u)
{
    return ((((c[5] * u + c[4]) * u + c[3]) * u + c[2]) * u + c[1]) * u + c[0];
}

static double polynomial_slope(const double c[6], double u)
{
    return (((5.0 * c[5] * u + 4.0 * c[4]) * u + 3.0 * c[3]) * u + 2.0 * c[2]) * u + c[1];
}

static double clamp_unit(double u)
{
    return u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
}

static double guess_u(const jm_segment *segment, double x)
{
    double spacing = (segment->x_end - segment->x_start) / (JM_U_SAMPLES - 1);
    double position = (x - segment->x_start) / spacing;
    int k = (int)position;
    double t, t2, t3;
    if (k < 0) k = 0;
    if (k > JM_U_SAMPLES - 2) k = JM_U_SAMPLES - 2;
    t = position - k;
    t2 = t * t;
    t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * segment->u_at[k]
        + (t3 - 2 * t2 + t) * spacing * segment->du_dx_at[k]
        + (-2 * t3 + 3 * t2) * segment->u_at[k + 1]
        + (t3 - t2) * spacing * segment->du_dx_at[k + 1];
}

static double solve_u(const jm_segment *segment, double x)
{
    double u = clamp_unit(guess_u(segment, x));
    double error = polynomial(segment->power_x, u) - x;
    int iteration = 0;
    while (fabs(error) > JM_U_TOLERANCE && iteration < JM_U_MAX_ITERATIONS) {
        double slope = polynomial_slope(segment->power_x, u);
        if (slope == 0.0) break;
        u = clamp_unit(u - error / slope);
        error = polynomial(segment->power_x, u) - x;
        iteration++;
    }
    return u;
}

static int find_segment(const jm_curve *curve, double x)
{
    int i;
    for (i = 0; i < curve->segment_count; i++) {
        if (x >= curve->segment[i].x_start && x < curve->segment[i].x_end) return i;
    }
    return curve->segment_count - 1;
}

void jm_curve_evaluate(const jm_curve *curve, double x, double *value, double *slope)
{
    const jm_segment *segment;
    double u;
    if (x != x) {
        *value = x;
        *slope = x;
        return;
    }
    if (x < curve->x0) {
        *value = curve->y0 + curve->dydx0 * (x - curve->x0);
        *slope = curve->dydx0;
        return;
    }
    if (x > curve->x1) {
        *value = curve->y1 + curve->dydx1 * (x - curve->x1);
        *slope = curve->dydx1;
        return;
    }
    segment = &curve->segment[find_segment(curve, x)];
    u = solve_u(segment, x);
    *value = polynomial(segment->power_y, u);
    *slope = polynomial_slope(segment->power_y, u) / polynomial_slope(segment->power_x, u);
}
