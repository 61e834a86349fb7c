/* The muscles of the reduced jaw models, shared by both TMJ models (jaw_model.c, jaw_saloon.c):
 * rigid-tendon Millard2012EquilibriumMuscle with fixed-width pennation and fibre damping, and
 * OpenSim's first-order activation dynamics. A muscle's line (its length, lengthening speed and
 * arm) is the model's business; from there on the muscle is the same in every TMJ. Header of
 * static functions, included by the one model file an FMU is built from. */
#ifndef JAW_MUSCLES_H
#define JAW_MUSCLES_H

#include <math.h>
#include <string.h>
#include "jaw_model.h"
#include "jaw_curves.h"

#define JM_SIGNIFICANT_REAL 2.0097183471152322e-14

static double clamp(double value, double low, double high)
{
    return value < low ? low : (value > high ? high : value);
}

/* Fibre length and cos(pennation) of the fixed-width model for a path length. */
static double fiber_length_of(const jm_muscle_constants *m, double length, double *cos_p)
{
    double along = length - m->tendon_slack_length;
    double fiber = m->minimum_fiber_length, sin_p;
    if (along >= m->minimum_fiber_length_along_tendon) {
        fiber = sqrt(m->parallelogram_height * m->parallelogram_height + along * along);
        if (fiber > m->minimum_fiber_length) {
            *cos_p = along / fiber;
            return fiber;
        }
    }
    fiber = fiber > m->minimum_fiber_length ? fiber : m->minimum_fiber_length;
    sin_p = m->parallelogram_height / fiber;
    *cos_p = sqrt(1.0 - sin_p * sin_p);
    return fiber;
}

/* Per-muscle quantities of one evaluation. The muscles are visited in passes (lines, fibres,
 * tensions, generalized forces) so that the long-latency square roots and divisions of
 * different muscles overlap. */
typedef struct {
    double length[JM_MUSCLE_COUNT], inverse_length[JM_MUSCLE_COUNT], speed[JM_MUSCLE_COUNT], fiber[JM_MUSCLE_COUNT];
    double cos_p[JM_MUSCLE_COUNT], norm_velocity[JM_MUSCLE_COUNT];
    int moving[JM_MUSCLE_COUNT];
} jm_lines;

/* Fibre length, pennation and normalized fibre speed (zero while the tendon is short). */
static void fiber_kinematics(const jm_muscle_constants *m, double length, double speed, jm_lines *lines, int i)
{
    double cos_p;
    double fiber = fiber_length_of(m, length, &cos_p);
    lines->fiber[i] = fiber;
    lines->cos_p[i] = cos_p;
    lines->moving[i] = length - fiber * cos_p >= m->tendon_slack_length - JM_SIGNIFICANT_REAL;
    lines->norm_velocity[i] = lines->moving[i] ? speed * cos_p * m->inverse_velocity_scale : 0.0;
}

/* Rigid-tendon Millard2012EquilibriumMuscle tension along the path, and its slopes.
 * `excited`: the excitation is positive. With activation and excitation both zero the
 * active force and its slopes are zero and stay zero over the step, so the active
 * force-length and force-velocity curves are not read. */
static void tension(const jm_constants *k, const jm_muscle_constants *m, double activation, int excited,
                    const jm_lines *lines, int i, jm_pull *pull)
{
    double fiber = lines->fiber[i], cos_p = lines->cos_p[i], norm_velocity = lines->norm_velocity[i];
    double norm_length = fiber * m->inverse_optimal_fiber_length;
    double a = clamp(activation, m->minimum_activation, 1.0);
    double fal = 0.0, fal_slope = 0.0, fpe, fpe_slope, fv = 1.0, fv_slope = 0.0, fiber_force, scale;
    pull->force = pull->force_slope_length = pull->force_slope_speed = pull->force_slope_activation = 0.0;
    if ((fiber <= m->minimum_fiber_length && norm_velocity <= 0.0) || fiber < m->minimum_fiber_length) return;
    jm_curve_evaluate(&k->data->curve[m->passive_curve], norm_length, &fpe, &fpe_slope);
    if (a > 0.0 || excited) {
        jm_curve_evaluate(&k->data->curve[m->active_curve], norm_length, &fal, &fal_slope);
        if (lines->moving[i]) jm_curve_evaluate(&k->data->curve[m->velocity_curve], norm_velocity, &fv, &fv_slope);
    }
    fiber_force = m->max_isometric_force * (a * fal * fv + fpe + m->fiber_damping * norm_velocity);
    if (fiber_force <= 0.0) return;
    scale = m->max_isometric_force * cos_p * cos_p;
    pull->force = fiber_force * cos_p;
    pull->force_slope_length = scale * (a * fal_slope * fv + fpe_slope) * m->inverse_optimal_fiber_length;
    pull->force_slope_speed = scale * (a * fal * fv_slope + m->fiber_damping) * m->inverse_velocity_scale;
    pull->force_slope_activation = activation >= m->minimum_activation && activation <= 1.0
        ? m->max_isometric_force * fal * fv * cos_p : 0.0;
}

static void activation_rate(const jm_muscle_constants *m, double excitation, double activation,
                            double *rate, double *slope)
{
    double a = clamp(activation, m->minimum_activation, 1.0);
    double scale = 0.5 + 1.5 * a, d = excitation - a;
    if (d > 0.0) {
        double r = 1.0 / scale, rt = r * m->inverse_activation_time_constant;
        *rate = d * rt;
        *slope = (-scale - 1.5 * d) * rt * r;
    } else {
        *rate = d * scale * m->inverse_deactivation_time_constant;
        *slope = (-scale + 1.5 * d) * m->inverse_deactivation_time_constant;
    }
}

/* The numbers of one muscle the dynamics read, from its fixed data and its parameters: the
 * fixed-width pennation model of the rigid-tendon Millard2012EquilibriumMuscle as
 * jawport.models.millard builds it (fibre width l_opt sin(phi_opt); the shortest fibre that of
 * the maximum pennation angle, or the active curve's start if that is longer). */
static void derive_muscle(const jm_muscle_data *d, const jm_muscle_parameters *p, jm_muscle_constants *m)
{
    double width = p->optimal_fiber_length * sin(p->pennation_angle_at_optimal);
    double pennated = d->maximum_pennation_angle > JM_SIGNIFICANT_REAL ? width / sin(d->maximum_pennation_angle)
                                                                       : 0.01 * p->optimal_fiber_length;
    double active = d->minimum_active_norm_fiber_length * p->optimal_fiber_length;
    memcpy(m->jaw_point, d->jaw_point, sizeof(m->jaw_point));
    memcpy(m->fixed_point, d->fixed_point, sizeof(m->fixed_point));
    m->max_isometric_force = p->max_isometric_force;
    m->tendon_slack_length = p->tendon_slack_length;
    m->fiber_damping = d->fiber_damping;
    m->minimum_activation = d->minimum_activation;
    m->parallelogram_height = width;
    m->minimum_fiber_length = fmax(JM_SIGNIFICANT_REAL, fmax(active, pennated));
    m->minimum_fiber_length_along_tendon = pennated * cos(d->maximum_pennation_angle);
    m->active_curve = d->active_curve;
    m->passive_curve = d->passive_curve;
    m->velocity_curve = d->velocity_curve;
    m->inverse_optimal_fiber_length = 1.0 / p->optimal_fiber_length;
    m->inverse_velocity_scale = 1.0 / (p->optimal_fiber_length * d->max_contraction_velocity);
    m->inverse_activation_time_constant = 1.0 / p->activation_time_constant;
    m->inverse_deactivation_time_constant = 1.0 / p->deactivation_time_constant;
}

#endif
