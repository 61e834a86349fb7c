/* Reduced-coordinate dynamics of the ported jaw and its fixed-substep integrator.
 *
 * Equations: M(q) qdd = Q_gravity + Q_muscles + Q_laws - m Jc^T b(q, qd), with
 * M = m Jc^T Jc + diag(Izz, 0) (the jaw turns about the fixed z direction only), Jc the
 * COM Jacobian and b the velocity-product part of the COM acceleration. Muscles are
 * rigid-tendon Millard2012EquilibriumMuscle (fixed-width pennation), activations follow
 * OpenSim's first-order model.
 *
 * Integrator: ROS2, the two-stage second-order Rosenbrock(-W) method of Verwer et al.
 * (1999), gamma = 1 + 1/sqrt(2), L-stable; its matrix carries the muscle and law damping
 * and stiffness, which are what make the system stiff. It stays second order for any
 * approximation of the Jacobian. */
#include <math.h>
#include <string.h>
#include "jaw_model.h"

#define JM_SIGNIFICANT_REAL 2.0097183471152322e-14
#define JM_GAMMA 1.7071067811865475

typedef struct {
    double cos_q, sin_q, travel, drop, drop_slope, drop_curvature;
} jm_pose;

typedef struct {
    double position[3];
    double jacobian[2][2];  /* rows x, y; columns opening, protrusion */
    double bias[2];         /* velocity-product acceleration in x, y */
} jm_point;

typedef struct {
    double force, force_slope_length, force_slope_speed;
    double direction[3];    /* unit vector from the jaw point to the fixed point */
} jm_pull;

typedef struct {
    jm_pose pose;
    jm_point com;
    jm_point attachment[JM_MUSCLE_COUNT];
    jm_pull pull[JM_MUSCLE_COUNT];
} jm_detail;

static double clamp(double value, double low, double high)
{
    return value < low ? low : (value > high ? high : value);
}

static jm_pose pose_of(const jm_constants *k, const double q[2])
{
    jm_pose pose;
    double s = q[1];
    pose.cos_q = cos(q[0]);
    pose.sin_q = sin(q[0]);
    pose.travel = s;
    pose.drop = ((k->path[0] * s + k->path[1]) * s + k->path[2]) * s;
    pose.drop_slope = (3.0 * k->path[0] * s + 2.0 * k->path[1]) * s + k->path[2];
    pose.drop_curvature = 6.0 * k->path[0] * s + 2.0 * k->path[1];
    return pose;
}

/* Position, Jacobian and velocity-product acceleration of a jaw-fixed point (ICP p0). */
static void point_motion(const jm_constants *k, const jm_pose *pose, const double p0[3],
                         const double qd[2], jm_point *point)
{
    double rx = p0[0] - k->centre[0], ry = p0[1] - k->centre[1];
    double turned_x = pose->cos_q * rx + pose->sin_q * ry;
    double turned_y = -pose->sin_q * rx + pose->cos_q * ry;
    point->position[0] = turned_x + k->centre[0] + pose->travel;
    point->position[1] = turned_y + k->centre[1] + pose->drop;
    point->position[2] = p0[2];
    point->jacobian[0][0] = turned_y;
    point->jacobian[0][1] = 1.0;
    point->jacobian[1][0] = -turned_x;
    point->jacobian[1][1] = pose->drop_slope;
    point->bias[0] = -turned_x * qd[0] * qd[0];
    point->bias[1] = -turned_y * qd[0] * qd[0] + pose->drop_curvature * qd[1] * qd[1];
}

static double fiber_length_of(const jm_muscle_constants *m, double length)
{
    double along = length - m->tendon_slack_length;
    double fiber = m->minimum_fiber_length;
    if (along >= m->minimum_fiber_length_along_tendon) {
        fiber = sqrt(m->parallelogram_height * m->parallelogram_height + along * along);
    }
    return fiber > m->minimum_fiber_length ? fiber : m->minimum_fiber_length;
}

/* Rigid-tendon Millard2012EquilibriumMuscle tension for a path length and lengthening speed. */
static void tension(const jm_constants *k, const jm_muscle_constants *m, double activation,
                    double length, double speed, jm_pull *pull)
{
    double fiber = fiber_length_of(m, length);
    double sin_p = m->parallelogram_height / fiber, cos_p = sqrt(1.0 - sin_p * sin_p);
    double norm_length = fiber / m->optimal_fiber_length, velocity_scale = m->optimal_fiber_length * m->max_contraction_velocity;
    double a = clamp(activation, m->minimum_activation, 1.0);
    double fal, fal_slope, fpe, fpe_slope, fv = 1.0, fv_slope = 0.0, norm_velocity = 0.0, fiber_force;
    jm_curve_evaluate(&k->curve[m->active_curve], norm_length, &fal, &fal_slope);
    jm_curve_evaluate(&k->curve[m->passive_curve], norm_length, &fpe, &fpe_slope);
    if (length - fiber * cos_p >= m->tendon_slack_length - JM_SIGNIFICANT_REAL) {
        norm_velocity = speed * cos_p / velocity_scale;
        jm_curve_evaluate(&k->curve[m->velocity_curve], norm_velocity, &fv, &fv_slope);
    }
    pull->force = pull->force_slope_length = pull->force_slope_speed = 0.0;
    if ((fiber <= m->minimum_fiber_length && norm_velocity <= 0.0) || fiber < m->minimum_fiber_length) return;
    fiber_force = m->max_isometric_force * (a * fal * fv + fpe + m->fiber_damping * norm_velocity);
    if (fiber_force <= 0.0) return;
    pull->force = fiber_force * cos_p;
    pull->force_slope_length = m->max_isometric_force * (a * fal_slope * fv + fpe_slope) / m->optimal_fiber_length * cos_p * cos_p;
    pull->force_slope_speed = m->max_isometric_force * (a * fal * fv_slope + m->fiber_damping) / velocity_scale * cos_p * cos_p;
}

static void muscle_pull(const jm_constants *k, const jm_muscle_constants *m, double activation,
                        const jm_point *point, const double qd[2], jm_pull *pull)
{
    double d[3], length, speed;
    int i;
    for (i = 0; i < 3; i++) d[i] = m->fixed_point[i] - point->position[i];
    length = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (i = 0; i < 3; i++) pull->direction[i] = d[i] / length;
    speed = -(pull->direction[0] * (point->jacobian[0][0] * qd[0] + point->jacobian[0][1] * qd[1])
              + pull->direction[1] * (point->jacobian[1][0] * qd[0] + point->jacobian[1][1] * qd[1]));
    tension(k, m, activation, length, speed, pull);
}

static double law_force(const jm_coordinate_law *law, double damping, double q, double qd, double *slope)
{
    double below = q < law->lower ? law->lower - q : 0.0;
    double above = q > law->upper ? q - law->upper : 0.0;
    *slope = -2.0 * law->stiffness * (below + above);
    return law->stiffness * (below * below - above * above) - damping * qd;
}

static void activation_rate(const jm_muscle_constants *m, double excitation, double activation,
                            double *rate, double *slope)
{
    double a = clamp(activation, m->minimum_activation, 1.0);
    double scale = 0.5 + 1.5 * a;
    if (excitation > a) {
        *rate = (excitation - a) / (m->activation_time_constant * scale);
        *slope = (-scale - 1.5 * (excitation - a)) / (m->activation_time_constant * scale * scale);
    } else {
        *rate = (excitation - a) * scale / m->deactivation_time_constant;
        *slope = (-scale + 1.5 * (excitation - a)) / m->deactivation_time_constant;
    }
}

/* Adds J^T u f and the approximate damping and stiffness J^T u u^T J (-df/dv, -df/dl). */
static void add_pull(const jm_point *point, const jm_pull *pull, double Q[2], double C[2][2], double K[2][2])
{
    double g[2];
    int i, j;
    for (j = 0; j < 2; j++) {
        g[j] = pull->direction[0] * point->jacobian[0][j] + pull->direction[1] * point->jacobian[1][j];
        Q[j] += g[j] * pull->force;
    }
    for (i = 0; i < 2; i++) {
        for (j = 0; j < 2; j++) {
            C[i][j] -= g[i] * g[j] * pull->force_slope_speed;
            K[i][j] -= g[i] * g[j] * pull->force_slope_length;
        }
    }
}

static void solve2(double A[2][2], const double b[2], double x[2])
{
    double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
    x[0] = (A[1][1] * b[0] - A[0][1] * b[1]) / det;
    x[1] = (A[0][0] * b[1] - A[1][0] * b[0]) / det;
}

static void mass_matrix(const jm_constants *k, const jm_point *com, double M[2][2])
{
    int i, j;
    for (i = 0; i < 2; i++) {
        for (j = 0; j < 2; j++) {
            M[i][j] = k->mass * (com->jacobian[0][i] * com->jacobian[0][j] + com->jacobian[1][i] * com->jacobian[1][j]);
        }
    }
    M[0][0] += k->inertia_zz;
}

static void generalized_forces(const jm_constants *k, const jm_state *st, const jm_point *com,
                               const double q[2], const double qd[2], double Q[2], double C[2][2], double K[2][2])
{
    double g = st->gravity, slope;
    int j;
    memset(C, 0, 4 * sizeof(double));
    memset(K, 0, 4 * sizeof(double));
    for (j = 0; j < 2; j++) {
        double gravity_x = k->mass * g * k->gravity_direction[0] - k->mass * com->bias[0];
        double gravity_y = k->mass * g * k->gravity_direction[1] - k->mass * com->bias[1];
        Q[j] = com->jacobian[0][j] * gravity_x + com->jacobian[1][j] * gravity_y;
    }
    Q[0] += law_force(&k->opening, st->opening_damping, q[0], qd[0], &slope);
    K[0][0] += slope;
    C[0][0] -= st->opening_damping;
    Q[1] += law_force(&k->protrusion, st->protrusion_damping, q[1], qd[1], &slope);
    K[1][1] += slope;
    C[1][1] -= st->protrusion_damping;
}

static void evaluate(const jm_constants *k, const jm_state *st, const double q[2], const double qd[2],
                     const double activation[], jm_evaluation *ev, jm_detail *detail)
{
    double Q[2], C[2][2], K[2][2], M[2][2];
    int i;
    detail->pose = pose_of(k, q);
    point_motion(k, &detail->pose, k->com, qd, &detail->com);
    generalized_forces(k, st, &detail->com, q, qd, Q, C, K);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        const jm_muscle_constants *m = &k->muscle[i];
        point_motion(k, &detail->pose, m->jaw_point, qd, &detail->attachment[i]);
        muscle_pull(k, m, activation[i], &detail->attachment[i], qd, &detail->pull[i]);
        add_pull(&detail->attachment[i], &detail->pull[i], Q, C, K);
        activation_rate(m, st->excitation[i], activation[i], &ev->activation_rate[i], &ev->activation_slope[i]);
    }
    mass_matrix(k, &detail->com, M);
    solve2(M, Q, ev->qdd);
    for (i = 0; i < 2; i++) {
        double column_c[2] = {C[0][i], C[1][i]}, column_k[2] = {K[0][i], K[1][i]}, x[2];
        solve2(M, column_c, x);
        ev->damping[0][i] = x[0];
        ev->damping[1][i] = x[1];
        solve2(M, column_k, x);
        ev->stiffness[0][i] = x[0];
        ev->stiffness[1][i] = x[1];
    }
}

/* Solves (I - gamma h J) k = r for the mechanical block J = [[0, I], [K, D]]. */
static void solve_mechanics(const jm_evaluation *ev, double gh, const double rq[2], const double rv[2],
                            double kq[2], double kv[2])
{
    double A[2][2], b[2];
    int i, j;
    for (i = 0; i < 2; i++) {
        b[i] = rv[i];
        for (j = 0; j < 2; j++) {
            A[i][j] = (i == j ? 1.0 : 0.0) - gh * ev->damping[i][j] - gh * gh * ev->stiffness[i][j];
            b[i] += gh * ev->stiffness[i][j] * rq[j];
        }
    }
    solve2(A, b, kv);
    for (i = 0; i < 2; i++) kq[i] = rq[i] + gh * kv[i];
}

/* One ROS2 step; `first` is the evaluation at the current state. */
static void substep(const jm_constants *k, jm_state *st, const jm_evaluation *start, double h)
{
    jm_evaluation second;
    const jm_evaluation first = *start;
    jm_detail detail;
    double k1q[2], k1v[2], k2q[2], k2v[2], r2q[2], r2v[2], q[2], qd[2];
    double k1a[JM_MUSCLE_COUNT], a[JM_MUSCLE_COUNT], gh = JM_GAMMA * h;
    int i;
    solve_mechanics(&first, gh, st->qd, first.qdd, k1q, k1v);
    for (i = 0; i < 2; i++) {
        q[i] = st->q[i] + h * k1q[i];
        qd[i] = st->qd[i] + h * k1v[i];
    }
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        k1a[i] = first.activation_rate[i] / (1.0 - gh * first.activation_slope[i]);
        a[i] = st->activation[i] + h * k1a[i];
    }
    evaluate(k, st, q, qd, a, &second, &detail);
    for (i = 0; i < 2; i++) {
        r2q[i] = qd[i] - 2.0 * k1q[i];
        r2v[i] = second.qdd[i] - 2.0 * k1v[i];
    }
    solve_mechanics(&first, gh, r2q, r2v, k2q, k2v);
    for (i = 0; i < 2; i++) {
        st->q[i] += h * (1.5 * k1q[i] + 0.5 * k2q[i]);
        st->qd[i] += h * (1.5 * k1v[i] + 0.5 * k2v[i]);
    }
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        double k2a = (second.activation_rate[i] - 2.0 * k1a[i]) / (1.0 - gh * first.activation_slope[i]);
        st->activation[i] += h * (1.5 * k1a[i] + 0.5 * k2a);
    }
}

static int state_is_finite(const jm_state *st)
{
    int i, finite = isfinite(st->q[0]) && isfinite(st->q[1]) && isfinite(st->qd[0]) && isfinite(st->qd[1]);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) finite = finite && isfinite(st->activation[i]);
    return finite;
}

void jm_model_reset(jm_model *model)
{
    const jm_constants *k = &JM_CONSTANTS;
    memset(model, 0, sizeof(*model));
    model->state.gravity = k->gravity;
    model->state.opening_damping = k->opening.damping;
    model->state.protrusion_damping = k->protrusion.damping;
    model->state.internal_step = k->internal_step;
    model->state.initial_activation = k->initial_activation;
}

/* Sets the initial state from the parameters (ICP at rest). */
void jm_model_start(jm_model *model)
{
    int i;
    model->state.q[0] = model->state.q[1] = 0.0;
    model->state.qd[0] = model->state.qd[1] = 0.0;
    for (i = 0; i < JM_MUSCLE_COUNT; i++) model->state.activation[i] = model->state.initial_activation;
    model->outputs_valid = 0;
}

/* Advances by `step` seconds in equal substeps no longer than the internal step.
 * Returns 0, or -1 (state unchanged) if the result would not be finite. */
int jm_model_advance(jm_model *model, double step)
{
    jm_state next = model->state;
    jm_evaluation start;
    jm_detail detail;
    long count = (long)ceil(step / next.internal_step - 1e-9), i;
    double h;
    if (count < 1) count = 1;
    h = step / count;
    for (i = 0; i < count; i++) {
        if (i == 0 && model->outputs_valid) start = model->evaluation;
        else evaluate(&JM_CONSTANTS, &next, next.q, next.qd, next.activation, &start, &detail);
        substep(&JM_CONSTANTS, &next, &start, h);
    }
    if (!state_is_finite(&next)) return -1;
    next.time = model->state.time + step;
    model->state = next;
    model->outputs_valid = 0;
    return 0;
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Wrench of the TMJ on the jaw (constraint plus coordinate laws): force, moment about the COM. */
static void constraint_wrench(const jm_constants *k, const jm_state *st, const jm_evaluation *ev,
                              const jm_detail *d, double force[3], double moment[3])
{
    double accel[3], arm[3], pull[3], m_pull[3], r_xz, r_yz, wz = -st->qd[0], az = -ev->qdd[0];
    int i, j;
    for (j = 0; j < 2; j++) {
        accel[j] = d->com.jacobian[j][0] * ev->qdd[0] + d->com.jacobian[j][1] * ev->qdd[1] + d->com.bias[j];
    }
    accel[2] = 0.0;
    r_xz = d->pose.cos_q * k->inertia_xz + d->pose.sin_q * k->inertia_yz;
    r_yz = -d->pose.sin_q * k->inertia_xz + d->pose.cos_q * k->inertia_yz;
    for (j = 0; j < 3; j++) force[j] = k->mass * (accel[j] - st->gravity * k->gravity_direction[j]);
    moment[0] = r_xz * az - wz * wz * r_yz;
    moment[1] = r_yz * az + wz * wz * r_xz;
    moment[2] = k->inertia_zz * az;
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        for (j = 0; j < 3; j++) {
            pull[j] = d->pull[i].force * d->pull[i].direction[j];
            arm[j] = d->attachment[i].position[j] - d->com.position[j];
            force[j] -= pull[j];
        }
        cross(arm, pull, m_pull);
        for (j = 0; j < 3; j++) moment[j] -= m_pull[j];
    }
}

/* The TMJ wrench as two forces at the condyles: they sum to its force, their moments about
 * the joint centre equal its moment perpendicular to the intercondylar axis (z), and they
 * share the force along that axis equally. The moment about z is not represented. */
static void split_between_condyles(const jm_constants *k, const jm_detail *d, const double force[3],
                                   const double moment_com[3], jm_outputs *out)
{
    double centre[3], arm[3], shift[3], moment[3], difference[3];
    double half_width = 0.5 * (k->right_condyle[2] - k->left_condyle[2]);
    int j;
    centre[0] = k->centre[0] + d->pose.travel;
    centre[1] = k->centre[1] + d->pose.drop;
    centre[2] = k->centre[2];
    for (j = 0; j < 3; j++) arm[j] = d->com.position[j] - centre[j];
    cross(arm, force, shift);
    for (j = 0; j < 3; j++) moment[j] = moment_com[j] + shift[j];
    difference[0] = moment[1] / half_width;
    difference[1] = -moment[0] / half_width;
    difference[2] = 0.0;
    for (j = 0; j < 3; j++) {
        out->right_force[j] = 0.5 * (force[j] + difference[j]);
        out->left_force[j] = 0.5 * (force[j] - difference[j]);
    }
}

const jm_outputs *jm_model_outputs(jm_model *model)
{
    const jm_constants *k = &JM_CONSTANTS;
    jm_state *st = &model->state;
    jm_outputs *out = &model->outputs;
    jm_evaluation *ev = &model->evaluation;
    jm_detail detail;
    jm_point incisor;
    double force[3], moment[3];
    int i;
    if (model->outputs_valid) return out;
    evaluate(k, st, st->q, st->qd, st->activation, ev, &detail);
    constraint_wrench(k, st, ev, &detail, force, moment);
    split_between_condyles(k, &detail, force, moment, out);
    point_motion(k, &detail.pose, k->incisor, st->qd, &incisor);
    memcpy(out->incisor, incisor.position, sizeof(out->incisor));
    memcpy(out->qdd, ev->qdd, sizeof(out->qdd));
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        out->muscle_force[i] = detail.pull[i].force;
        out->activation[i] = clamp(st->activation[i], k->muscle[i].minimum_activation, 1.0);
    }
    model->outputs_valid = 1;
    return out;
}
