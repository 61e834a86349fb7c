/* The two-DOF joint's laws shared by both TMJ models (jaw_model.c, jaw_saloon.c): the
 * coordinate force laws (soft limits and damping) and the articular path (the cubic up to its
 * length, its end tangent beyond). Header of static functions, included by the one model file
 * an FMU is built from. */
#ifndef JAW_JOINT_H
#define JAW_JOINT_H

#include <string.h>
#include "jaw_model.h"

/* The generalized force of a coordinate law at (q, qd) (jm_coordinate_law) and its slope dQ/dq. */
static double law_force(const jm_coordinate_law *law, double q, double qd, double *slope)
{
    double below = q < law->lower ? law->lower - q : 0.0;
    double above = q > law->upper ? q - law->upper : 0.0;
    *slope = -2.0 * law->stiffness * (below + above);
    return law->stiffness * (below * below - above * above) - law->damping * qd;
}

/* The articular path of the parameters: the cubic up to its length, and its end (drop, slope). */
static jm_path path_of(const jm_parameters *p)
{
    const double *c = p->path_cubic;
    double length = p->path_length;
    jm_path path;
    memcpy(path.cubic, c, sizeof(path.cubic));
    path.length = length;
    path.end_drop = ((c[0] * length + c[1]) * length + c[2]) * length;
    path.end_slope = (3.0 * c[0] * length + 2.0 * c[1]) * length + c[2];
    return path;
}

/* Drop, drop slope and drop curvature of the articular path at the travel s [m]. */
static void path_at(const jm_path *path, double s, double *drop, double *slope, double *curvature)
{
    const double *c = path->cubic;
    if (s > path->length) {
        *drop = path->end_drop + path->end_slope * (s - path->length);
        *slope = path->end_slope;
        *curvature = 0.0;
        return;
    }
    *drop = ((c[0] * s + c[1]) * s + c[2]) * s;
    *slope = (3.0 * c[0] * s + 2.0 * c[1]) * s + c[2];
    *curvature = 6.0 * c[0] * s + 2.0 * c[1];
}

#endif
