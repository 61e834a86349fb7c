/* The two-DOF TMJ model's working constants and evaluation (included by jaw_model.h when the
 * FMU holds the two-DOF TMJ; the model is jaw_model.c). */
#ifndef JAW_TWO_DOF_H
#define JAW_TWO_DOF_H

/* The working constants of one instance: JM_DATA and the fixed parameters, with what follows
 * from them (jm_model_derive). The tunable parameters are read from the state. */
typedef struct {
    const jm_model_data *data;
    jm_path path;
    jm_coordinate_law opening, protrusion;
    double external_force_point[3];
    jm_bite_contact bite;       /* the bite contact's parameters, its normal made unit (zero if it was) */
    jm_muscle_constants muscle[JM_MUSCLE_COUNT];
} jm_constants;

typedef struct {
    double cos_q, sin_q, travel, drop, drop_slope, drop_curvature;
} jm_pose;

typedef struct {
    double position[3];
    double jacobian[2][2];  /* rows x, y; columns opening, protrusion */
    double bias[2];         /* velocity-product acceleration in x, y */
} jm_point;

/* Accelerations and the Jacobian blocks of the integrator at one state (q, qd, activation). */
typedef struct {
    double qdd[2];
    double damping[2][2];       /* d qdd / d qd */
    double stiffness[2][2];     /* d qdd / d q, geometric terms of the muscle lines included */
    double inverse_mass[2][2];
    jm_pose pose;
    jm_point com;
    jm_point damped;            /* the damped jaw point */
    jm_point loaded;            /* the point of the external force */
    jm_point bite[2];           /* the bite points (evaluated when the bite contact is on) */
    double bite_force[2][3];    /* the bite contact's force at each bite point [N] */
    jm_point attachment[JM_MUSCLE_COUNT];
    jm_pull pull[JM_MUSCLE_COUNT];
} jm_evaluation;


#endif
