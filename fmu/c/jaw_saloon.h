/* The saloon-door TMJ model's working constants and evaluation (included by jaw_model.h when the
 * FMU holds the saloon-door TMJ; the model is jaw_saloon.c). Three coordinates: opening [rad],
 * protrusion [m], lateral [rad]. */
#ifndef JAW_SALOON_H
#define JAW_SALOON_H

/* A 3 x 3 matrix. */
typedef struct {
    double m[3][3];
} jm_matrix;

/* An affine map x -> m[.][0..2] x + m[.][3]: a pose, or a derivative of a pose with respect to
 * the coordinates (a map whose homogeneous row, not stored, is zero instead of (0, 0, 0, 1)). */
typedef struct {
    double m[3][4];
} jm_affine;

/* The working constants of one instance: JM_DATA and the fixed parameters, with what follows
 * from them (jm_model_derive). The tunable parameters are read from the state. */
typedef struct {
    const jm_model_data *data;
    jm_path path;
    jm_coordinate_law opening, protrusion, lateral;
    double external_force_point[3];
    jm_affine compensation;     /* the fixed frame between the pins that puts the jaw at ICP for lateral 0 */
    jm_matrix inertia;          /* the jaw's inertia tensor about its COM at ICP [kg m^2] */
    jm_muscle_constants muscle[JM_MUSCLE_COUNT];
} jm_constants;

/* The jaw's pose G(q) and its derivatives: the jaw point p0 (at ICP) is at G (p0, 1). */
typedef struct {
    jm_affine pose;
    jm_affine first[JM_COORDINATE_COUNT];                           /* d G / d q_k */
    jm_affine second[JM_COORDINATE_COUNT][JM_COORDINATE_COUNT];     /* d2 G / d q_k d q_l */
} jm_kinematics;

typedef struct {
    double position[3];
    double jacobian[3][JM_COORDINATE_COUNT];    /* rows x, y, z; columns the coordinates */
} jm_point;

/* A muscle's line: unit vector from the jaw point to the fixed point, length, and arm (the
 * generalized force per newton of tension). */
typedef struct {
    double direction[3], arm[JM_COORDINATE_COUNT], length;
} jm_line;

/* What depends on the coordinates only. */
typedef struct {
    jm_kinematics kinematics;
    double angular[3][JM_COORDINATE_COUNT];     /* angular velocity per coordinate rate (columns) */
    jm_matrix inertia;                          /* the jaw's inertia tensor about its COM, ground axes */
    double inverse_mass[JM_COORDINATE_COUNT][JM_COORDINATE_COUNT];
    jm_point com, damped, loaded, attachment[JM_MUSCLE_COUNT];
    jm_line line[JM_MUSCLE_COUNT];
} jm_configuration;

/* Accelerations and the Jacobian blocks of the integrator at one state (q, qd, activation). */
typedef struct {
    double qdd[JM_COORDINATE_COUNT];
    double damping[JM_COORDINATE_COUNT][JM_COORDINATE_COUNT];     /* d qdd / d qd */
    double stiffness[JM_COORDINATE_COUNT][JM_COORDINATE_COUNT];   /* d qdd / d q */
    double inverse_mass[JM_COORDINATE_COUNT][JM_COORDINATE_COUNT];
    double angular_velocity[3];
    double com_bias[3], angular_bias[3];    /* velocity-product accelerations of the COM and of the turn */
    jm_pull pull[JM_MUSCLE_COUNT];
    jm_configuration at;
} jm_evaluation;

#endif
