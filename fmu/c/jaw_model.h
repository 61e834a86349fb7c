/* The ported jaw in reduced coordinates q = (tmj_opening [rad], tmj_protrusion [m]).
 *
 * SI frame: x anterior, y up, z to the subject's right. All model data are constants of
 * jaw_constants.c (written by the jawport generator); everything that changes lives in a
 * jm_model instance, so any number of instances can run in one process. */
#ifndef JAW_MODEL_H
#define JAW_MODEL_H

#include <stddef.h>
#include "jaw_generated.h"

typedef struct {
    double power_x[6];      /* x(u) of the segment in the power basis, constant term first */
    double power_y[6];
    double x_start, x_end;
    double u_at[JM_U_SAMPLES];     /* Bezier parameter at evenly spaced x over the segment */
    double du_dx_at[JM_U_SAMPLES];
} jm_segment;

/* OpenSim SmoothSegmentedFunction: quintic Bezier segments on [x0, x1], linear outside. */
typedef struct {
    int segment_count;
    jm_segment segment[JM_MAX_SEGMENTS];
    double x0, x1, y0, y1, dydx0, dydx1;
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
} jm_muscle_constants;

typedef struct {
    double lower, upper, stiffness, damping;   /* SI: rad or m */
} jm_coordinate_law;

typedef struct {
    double mass;
    double com[3];              /* at ICP [m] */
    double inertia_zz;          /* about the COM, axis z [kg m^2] */
    double inertia_xz, inertia_yz;
    double centre[3];           /* joint centre at ICP [m] */
    double path[3];             /* drop y(s) = path[0] s^3 + path[1] s^2 + path[2] s [m] */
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

/* Everything an FMU state snapshot needs: plain data, no pointers. */
typedef struct {
    double time;
    double q[2], qd[2];
    double activation[JM_MUSCLE_COUNT];
    double excitation[JM_MUSCLE_COUNT];
    double gravity, opening_damping, protrusion_damping, internal_step, initial_activation;
} jm_state;

typedef struct {
    double qdd[2];
    double incisor[3];
    double left_force[3], right_force[3];
    double muscle_force[JM_MUSCLE_COUNT];
    double activation[JM_MUSCLE_COUNT];
} jm_outputs;

/* Accelerations, activation rates and the matrices of the integrator at one state. */
typedef struct {
    double qdd[2];
    double damping[2][2];   /* approximate d qdd / d qd */
    double stiffness[2][2]; /* approximate d qdd / d q */
    double activation_rate[JM_MUSCLE_COUNT], activation_slope[JM_MUSCLE_COUNT];
} jm_evaluation;

/* outputs_valid: outputs and evaluation belong to the current state and inputs; every
 * change of state, input or parameter clears it. */
typedef struct {
    jm_state state;
    jm_outputs outputs;
    jm_evaluation evaluation;
    int outputs_valid;
} jm_model;

void jm_curve_evaluate(const jm_curve *curve, double x, double *value, double *slope);
void jm_model_reset(jm_model *model);
void jm_model_start(jm_model *model);
int jm_model_advance(jm_model *model, double step);
const jm_outputs *jm_model_outputs(jm_model *model);

#endif
