/* The ported jaw in reduced coordinates q = (tmj_opening [rad], tmj_protrusion [m]).
 *
 * SI frame: x anterior, y up, z to the subject's right. All model data are constants of
 * jaw_constants.c (written by the jawport generator), the muscle curves among them as
 * tables of quintic pieces (jaw_curves.h); everything that changes lives in a jm_model
 * instance, so any number of instances can run in one process. */
#ifndef JAW_MODEL_H
#define JAW_MODEL_H

#include <stddef.h>
#include "jaw_generated.h"

/* One Bezier segment of a curve on [x_start, x_end], split into `count` equal pieces; on
 * piece i the curve is the quintic sum_k piece[first + i][k] t^k, t in [0, 1] along the piece. */
typedef struct {
    double x_start, x_end, inverse_spacing;
    int first, count;
} jm_segment;

/* OpenSim SmoothSegmentedFunction as quintic Hermite pieces on [x0, x1], linear outside. */
typedef struct {
    int segment_count;
    jm_segment segment[JM_MAX_SEGMENTS];
    double x0, x1, y0, y1, dydx0, dydx1;
    const double (*piece)[6];
} jm_curve;

typedef struct {
    const char *name;
    double jaw_point[3];     /* attachment on the jaw at ICP [m] */
    double fixed_point[3];   /* attachment on the fixed body [m] */
    double max_isometric_force, optimal_fiber_length, tendon_slack_length;
    double parallelogram_height, minimum_fiber_length, minimum_fiber_length_along_tendon;
    double max_contraction_velocity, fiber_damping;
    double activation_time_constant, deactivation_time_constant, minimum_activation;
    int active_curve, passive_curve, velocity_curve;
    double inverse_optimal_fiber_length, inverse_velocity_scale;  /* 1 / optimal fiber length, 1 / (it * vmax) */
    double inverse_activation_time_constant, inverse_deactivation_time_constant;
} jm_muscle_constants;

typedef struct {
    double lower, upper, stiffness, damping;   /* SI: rad or m; damping 0 in the port (the jaw damping acts instead) */
} jm_coordinate_law;

/* The articular path: drop y(s) = ((cubic[0] s + cubic[1]) s + cubic[2]) s [m] for s <= length,
 * end_drop + end_slope (s - length) beyond (the end tangent). */
typedef struct {
    double cubic[3];
    double length, end_drop, end_slope;
} jm_path;

/* ArtiSynth's frame damping of the jaw: force -translational v(point), torque -rotational omega. */
typedef struct {
    double point[3];            /* damped jaw point at ICP [m] */
    double translational;       /* default [N s/m] */
    double rotational;          /* default [N m s/rad] */
} jm_damping;

typedef struct {
    double mass;
    double com[3];              /* at ICP [m] */
    double inertia_zz;          /* about the COM, axis z [kg m^2] */
    double inertia_xz, inertia_yz;
    double centre[3];           /* joint centre at ICP [m] */
    jm_path path;
    jm_damping damping;
    double left_condyle[3], right_condyle[3], incisor[3];
    double gravity_direction[3];
    double gravity;             /* default magnitude [m/s^2] */
    double internal_step;       /* default substep [s] */
    double initial_activation;
    jm_coordinate_law opening, protrusion;
    jm_muscle_constants muscle[JM_MUSCLE_COUNT];
    jm_curve curve[JM_CURVE_COUNT];
} jm_constants;

extern const jm_constants JM_CONSTANTS;

/* Everything an FMU state snapshot needs: plain data, no pointers. previous_* is the state
 * one substep of previous_step seconds back and its acceleration (the two-step history of
 * the integrator); previous_step = 0 when there is none. */
typedef struct {
    double time;
    double q[2], qd[2];
    double activation[JM_MUSCLE_COUNT];
    double excitation[JM_MUSCLE_COUNT];
    double gravity, translational_damping, rotational_damping, internal_step, initial_activation;
    double previous_q[2], previous_qd[2], previous_qdd[2];
    double previous_activation[JM_MUSCLE_COUNT];
    double previous_step;
} jm_state;

typedef struct {
    double qdd[2];
    double incisor[3];
    double left_force[3], right_force[3];
    double muscle_force[JM_MUSCLE_COUNT];
    double activation[JM_MUSCLE_COUNT];
} jm_outputs;

typedef struct {
    double cos_q, sin_q, travel, drop, drop_slope, drop_curvature;
} jm_pose;

typedef struct {
    double position[3];
    double jacobian[2][2];  /* rows x, y; columns opening, protrusion */
    double bias[2];         /* velocity-product acceleration in x, y */
} jm_point;

typedef struct {
    double force, force_slope_length, force_slope_speed, force_slope_activation;
    double direction[3];    /* unit vector from the jaw point to the fixed point */
    double arm[2];          /* generalized force per newton of tension */
} jm_pull;

/* Accelerations and the Jacobian blocks of the integrator at one state (q, qd, activation). */
typedef struct {
    double qdd[2];
    double damping[2][2];       /* d qdd / d qd */
    double stiffness[2][2];     /* d qdd / d q, geometric terms of the muscle lines included */
    double inverse_mass[2][2];
    jm_pose pose;
    jm_point com;
    jm_point damped;            /* the damped jaw point */
    jm_point attachment[JM_MUSCLE_COUNT];
    jm_pull pull[JM_MUSCLE_COUNT];
} jm_evaluation;

/* outputs_valid: the evaluation and the outputs belong to the current state and parameters;
 * every change of state or parameter clears it. reactions_valid: so do the TMJ forces. */
typedef struct {
    jm_state state;
    jm_outputs outputs;
    jm_evaluation evaluation;
    int outputs_valid, reactions_valid;
} jm_model;

void jm_model_reset(jm_model *model);
void jm_model_start(jm_model *model);
int jm_model_advance(jm_model *model, double step);
const jm_outputs *jm_model_outputs(jm_model *model);
const jm_outputs *jm_model_reactions(jm_model *model);

#endif
