/* Reduced-coordinate dynamics of the ported jaw and its fixed-substep integrator.
 *
 * Equations: M(q) qdd = Q_gravity + Q_muscles + Q_laws + Q_damping + Q_external - m Jc^T b(q, qd), with
 * M = m Jc^T Jc + diag(Izz, 0) (the jaw turns about the fixed z direction only), Jc the
 * COM Jacobian and b the velocity-product part of the COM acceleration. The articular path
 * is the cubic up to its length and its end tangent beyond (drop slope constant, curvature 0).
 * Q_damping is ArtiSynth's frame damping of the jaw, F = -d_t v(p) at the damped jaw point p
 * and T = -d_r omega: Q_damping = -(d_t Jp^T Jp + d_r e0 e0^T) qd with Jp the point's Jacobian,
 * a damping matrix that depends on q. Q_external = Je^T F is the importer's force F (ground
 * frame) at a jaw point with Jacobian Je. Muscles are rigid-tendon Millard2012EquilibriumMuscle
 * (fixed-width pennation, fibre damping), activations follow OpenSim's first-order model.
 * The dynamics read the working constants of jm_model_derive (JM_DATA with the fixed
 * parameters and what follows from them) and the tunable parameters of the state.
 *
 * Integrator (state y = (q, qd, activation), substep h no longer than internal_step):
 * the linearly implicit two-step BDF2 of variable step (ratio w = h / previous h), one
 * evaluation of the dynamics per substep, at the current state:
 *   (a I - h A) dy = c (y_n - y_n-1) + h (f* - w A (y_n - y_n-1)),  y_n+1 = y_n + dy,
 *   a = (1 + 2w) / (1 + w), c = w^2 / (1 + w),
 * i.e. BDF2 with f(y_n+1) ~ f* + A (y_n+1 - y*) about the extrapolated state
 * y* = y_n + w (y_n - y_n-1). For the motion f* = f(y_n) + w (f(y_n) - f(y_n-1)) (the last two
 * evaluations), for the activations, which depend on the excitations only, f* = f(y*)
 * evaluated directly. A is the analytic Jacobian: d qdd / d (q, qd) of the muscles
 * (force-length and force-velocity slopes, the turning of the muscle lines), of the coordinate
 * laws, of the jaw damping (its damping matrix and the turning of Jp), of the external force
 * (the turning of Je), of gravity and of the configuration-dependent mass matrix, d qdd / d activation, and
 * d activation rate / d activation; only the velocity-product terms and the change of
 * pennation with length are left out. Second order for any A (the error of f* and of A
 * multiplies y_n+1 - y* = O(h^2)); A-stable and stiffly accurate like BDF2 as A approaches the
 * exact Jacobian. The first substep (no history) and a substep more than twice as long as the
 * one before are one step of ROS2, the two-stage second-order L-stable Rosenbrock-W method of
 * Verwer et al. (1999) (gamma = 1 + 1/sqrt(2)) with the same A. The evaluation at the state
 * after a communication step is kept and serves both the outputs and the next substep. */
#include <math.h>
#include <string.h>
#include "jaw_model.h"
#include "jaw_curves.h"

#define JM_SIGNIFICANT_REAL 2.0097183471152322e-14
#define JM_GAMMA 1.7071067811865475
#define JM_MAX_STEP_RATIO 2.0

static double clamp(double value, double low, double high)
{
    return value < low ? low : (value > high ? high : value);
}

static jm_pose pose_of(const jm_constants *k, const double q[2])
{
    const double *c = k->path.cubic;
    jm_pose pose;
    double s = q[1];
    pose.cos_q = cos(q[0]);
    pose.sin_q = sin(q[0]);
    pose.travel = s;
    if (s > k->path.length) {
        pose.drop = k->path.end_drop + k->path.end_slope * (s - k->path.length);
        pose.drop_slope = k->path.end_slope;
        pose.drop_curvature = 0.0;
        return pose;
    }
    pose.drop = ((c[0] * s + c[1]) * s + c[2]) * s;
    pose.drop_slope = (3.0 * c[0] * s + 2.0 * c[1]) * s + c[2];
    pose.drop_curvature = 6.0 * c[0] * s + 2.0 * c[1];
    return pose;
}

/* Position and Jacobian of a jaw-fixed point (ICP p0). */
static void point_motion(const jm_constants *k, const jm_pose *pose, const double p0[3], jm_point *point)
{
    double rx = p0[0] - k->data->centre[0], ry = p0[1] - k->data->centre[1];
    double turned_x = pose->cos_q * rx + pose->sin_q * ry;
    double turned_y = -pose->sin_q * rx + pose->cos_q * ry;
    point->position[0] = turned_x + k->data->centre[0] + pose->travel;
    point->position[1] = turned_y + k->data->centre[1] + pose->drop;
    point->position[2] = p0[2];
    point->jacobian[0][0] = turned_y;
    point->jacobian[0][1] = 1.0;
    point->jacobian[1][0] = -turned_x;
    point->jacobian[1][1] = pose->drop_slope;
}

/* The velocity-product acceleration of a point whose motion is known. */
static void velocity_bias(const jm_pose *pose, const double qd[2], jm_point *point)
{
    double turned_x = -point->jacobian[1][0], turned_y = point->jacobian[0][0];
    point->bias[0] = -turned_x * qd[0] * qd[0];
    point->bias[1] = -turned_y * qd[0] * qd[0] + pose->drop_curvature * qd[1] * qd[1];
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

/* Unit direction to the fixed point, arm g = d l / d q (negated), length and lengthening speed. */
static void muscle_line(const jm_muscle_constants *m, const jm_point *point, const double qd[2], jm_pull *pull,
                        double *length, double *inverse_length, double *speed)
{
    double d[3];
    int i;
    for (i = 0; i < 3; i++) d[i] = m->fixed_point[i] - point->position[i];
    *length = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    *inverse_length = 1.0 / *length;
    for (i = 0; i < 3; i++) pull->direction[i] = d[i] * *inverse_length;
    for (i = 0; i < 2; i++) {
        pull->arm[i] = pull->direction[0] * point->jacobian[0][i] + pull->direction[1] * point->jacobian[1][i];
    }
    *speed = -(pull->arm[0] * qd[0] + pull->arm[1] * qd[1]);
}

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

static double law_force(const jm_coordinate_law *law, double q, double qd, double *slope)
{
    double below = q < law->lower ? law->lower - q : 0.0;
    double above = q > law->upper ? q - law->upper : 0.0;
    *slope = -2.0 * law->stiffness * (below + above);
    return law->stiffness * (below * below - above * above) - law->damping * qd;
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

/* Sums over the muscles and the jaw damping of the generalized force Q and its slopes C = dQ/dqd, K = dQ/dq. */
typedef struct {
    double q0, q1, c00, c01, c11, k00, k01, k10, k11;
} jm_sums;

/* Adds Q += g f, and to C and K the muscle's terms: g f_v dv/dqd and g (f_l dl/dq + f_v dv/dq)
 * + f dg/dq, with g the arm, l the length (dl/dq = -g) and v = -g . qd the lengthening speed;
 * dg/dq holds the turning of the line and of the arm (the point's Jacobian has column 1
 * (1, drop slope)). */
static void add_pull(const jm_point *point, const jm_pull *pull, double inverse_length, double drop_curvature,
                     const double qd[2], jm_sums *sum)
{
    double g0 = pull->arm[0], g1 = pull->arm[1], f = pull->force, fl = pull->force_slope_length;
    double j00 = point->jacobian[0][0], j10 = point->jacobian[1][0], j11 = point->jacobian[1][1];
    double g00 = g0 * g0, g01 = g0 * g1, g11 = g1 * g1, t00, t01, t11, s0, s1, a0, a1;
    sum->q0 += g0 * f;
    sum->q1 += g1 * f;
    if (f == 0.0) return;
    t00 = (g00 - (j00 * j00 + j10 * j10)) * inverse_length + pull->direction[0] * j10 - pull->direction[1] * j00;
    t01 = (g01 - (j00 + j10 * j11)) * inverse_length;
    t11 = (g11 - (1.0 + j11 * j11)) * inverse_length + pull->direction[1] * drop_curvature;
    s0 = -(t00 * qd[0] + t01 * qd[1]);
    s1 = -(t01 * qd[0] + t11 * qd[1]);
    a0 = g0 * pull->force_slope_speed;
    a1 = g1 * pull->force_slope_speed;
    sum->c00 -= g0 * a0;
    sum->c01 -= g0 * a1;
    sum->c11 -= g1 * a1;
    sum->k00 += f * t00 - g00 * fl + a0 * s0;
    sum->k01 += f * t01 - g01 * fl + a0 * s1;
    sum->k10 += f * t01 - g01 * fl + a1 * s0;
    sum->k11 += f * t11 - g11 * fl + a1 * s1;
}

/* Velocity of the damped jaw point (x, y; it moves in the x-y plane). */
static void damped_velocity(const jm_point *point, const double qd[2], double v[2])
{
    v[0] = point->jacobian[0][0] * qd[0] + qd[1];
    v[1] = point->jacobian[1][0] * qd[0] + point->jacobian[1][1] * qd[1];
}

/* Adds the jaw damping Q = -D qd, D = d_t Jp^T Jp + d_r e0 e0^T, to the sums of Q, C = dQ/dqd = -D
 * and K = dQ/dq = -(dD/dq) qd. Jp has the columns (ty, -tx) (the turned arm of the point) and
 * (1, y'), y' the drop slope: D00 = d_t |arm|^2 + d_r, D01 = d_t u, D11 = d_t (1 + y'^2) with
 * u = ty - tx y'; the arm turns with the opening (d(tx, ty) = (ty, -tx)) and y' changes with the
 * protrusion by the curvature y'', so dD01/dq = -d_t (w, -tx y''), w = tx + ty y', and
 * dD11/dq = d_t (0, 2 y' y''). */
static void add_jaw_damping(const jm_state *st, const jm_point *point, double drop_curvature, const double qd[2],
                            jm_sums *sum)
{
    double dt = st->parameters.translational_damping;
    double ty = point->jacobian[0][0], tx = -point->jacobian[1][0], slope = point->jacobian[1][1];
    double u = ty - tx * slope, w = tx + ty * slope, bend = dt * drop_curvature;
    double d00 = dt * (tx * tx + ty * ty) + st->parameters.rotational_damping, d01 = dt * u, d11 = dt * (1.0 + slope * slope);
    sum->q0 -= d00 * qd[0] + d01 * qd[1];
    sum->q1 -= d01 * qd[0] + d11 * qd[1];
    sum->c00 -= d00;
    sum->c01 -= d01;
    sum->c11 -= d11;
    sum->k00 += dt * w * qd[1];
    sum->k01 += bend * tx * qd[1];
    sum->k10 += dt * w * qd[0];
    sum->k11 += bend * (tx * qd[0] - 2.0 * slope * qd[1]);
}

/* Adds the external force F (ground frame, at the jaw point `point`): Q = Jp^T F and its slope
 * K = dQ/dq = F . d2p/dq2. The arm turns with the opening (d2p/dq0^2 = (j10, -j00), Jp's first
 * column being (j00, j10) = (ty, -tx)) and the drop slope changes with the protrusion
 * (d2p/dq1^2 = (0, drop curvature)); d2p/dq0 dq1 = 0. F_z acts on the joint only. */
static void add_external_force(const jm_point *point, const double force[3], double drop_curvature, jm_sums *sum)
{
    double fx = force[0], fy = force[1];
    double j00 = point->jacobian[0][0], j10 = point->jacobian[1][0], j11 = point->jacobian[1][1];
    if (fx == 0.0 && fy == 0.0) return;
    sum->q0 += fx * j00 + fy * j10;
    sum->q1 += fx + fy * j11;
    sum->k00 += fx * j10 - fy * j00;
    sum->k11 += fy * drop_curvature;
}

static void add_sums(const jm_sums *sum, double Q[2], double C[2][2], double K[2][2])
{
    Q[0] += sum->q0;
    Q[1] += sum->q1;
    C[0][0] += sum->c00;
    C[0][1] += sum->c01;
    C[1][0] += sum->c01;
    C[1][1] += sum->c11;
    K[0][0] += sum->k00;
    K[0][1] += sum->k01;
    K[1][0] += sum->k10;
    K[1][1] += sum->k11;
}

/* 2 x 2 matrices as four doubles in row order (a pointer to the first element). */
static void invert2(const double *A, double *inverse)
{
    double r = 1.0 / (A[0] * A[3] - A[1] * A[2]);
    inverse[0] = A[3] * r;
    inverse[1] = -A[1] * r;
    inverse[2] = -A[2] * r;
    inverse[3] = A[0] * r;
}

static void multiply2(const double *A, const double x[2], double y[2])
{
    y[0] = A[0] * x[0] + A[1] * x[1];
    y[1] = A[2] * x[0] + A[3] * x[1];
}

static void solve2(const double *A, const double b[2], double x[2])
{
    double inverse[4];
    invert2(A, inverse);
    multiply2(inverse, b, x);
}

static void mass_matrix(const jm_constants *k, const jm_point *com, double M[2][2])
{
    int i, j;
    for (i = 0; i < 2; i++) {
        for (j = 0; j < 2; j++) {
            M[i][j] = k->data->mass * (com->jacobian[0][i] * com->jacobian[0][j] + com->jacobian[1][i] * com->jacobian[1][j]);
        }
    }
    M[0][0] += k->data->inertia_zz;
}

static void generalized_forces(const jm_constants *k, const jm_state *st, const jm_point *com,
                               const double q[2], const double qd[2], double Q[2], double C[2][2], double K[2][2])
{
    double g = st->parameters.gravity, slope;
    double gravity_x = k->data->mass * g * k->data->gravity_direction[0] - k->data->mass * com->bias[0];
    double gravity_y = k->data->mass * g * k->data->gravity_direction[1] - k->data->mass * com->bias[1];
    int j;
    memset(C, 0, 4 * sizeof(double));
    memset(K, 0, 4 * sizeof(double));
    for (j = 0; j < 2; j++) Q[j] = com->jacobian[0][j] * gravity_x + com->jacobian[1][j] * gravity_y;
    Q[0] += law_force(&k->opening, q[0], qd[0], &slope);
    K[0][0] += slope;
    C[0][0] -= k->opening.damping;
    Q[1] += law_force(&k->protrusion, q[1], qd[1], &slope);
    K[1][1] += slope;
    C[1][1] -= k->protrusion.damping;
}

/* Adds to K = dQ/dq the terms of gravity (the COM Jacobian turning) and -dM/dq qdd, so that
 * M^-1 K is d qdd / d q; dJc/d(opening) has the column (Jc[1][0], -Jc[0][0]), dJc/d(protrusion)
 * the column (0, drop curvature). */
static void add_mass_and_gravity(const jm_constants *k, const jm_state *st, const jm_evaluation *ev,
                                 const double qdd[2], double K[2][2])
{
    const jm_point *com = &ev->com;
    double turn[4], bend[4] = {0.0, 0.0, 0.0, 0.0};
    const double *dJ[2];
    double weight[2];
    int i, j, c, r;
    turn[0] = com->jacobian[1][0];
    turn[1] = 0.0;
    turn[2] = -com->jacobian[0][0];
    turn[3] = 0.0;
    bend[3] = ev->pose.drop_curvature;
    dJ[0] = turn;
    dJ[1] = bend;
    weight[0] = k->data->mass * st->parameters.gravity * k->data->gravity_direction[0] - k->data->mass * com->bias[0];
    weight[1] = k->data->mass * st->parameters.gravity * k->data->gravity_direction[1] - k->data->mass * com->bias[1];
    for (c = 0; c < 2; c++) {
        for (j = 0; j < 2; j++) {
            double dM_qdd = 0.0;
            for (i = 0; i < 2; i++) {
                double dM = 0.0;
                for (r = 0; r < 2; r++) dM += dJ[c][2 * r + j] * com->jacobian[r][i] + com->jacobian[r][j] * dJ[c][2 * r + i];
                dM_qdd += k->data->mass * dM * qdd[i];
            }
            K[j][c] += dJ[c][j] * weight[0] + dJ[c][2 + j] * weight[1] - dM_qdd;
        }
    }
}

/* The dynamics at (q, qd, activation): accelerations, Jacobian blocks and the detail the
 * outputs are made of. */
static void evaluate(const jm_constants *k, const jm_state *st, const double q[2], const double qd[2],
                     const double activation[], jm_evaluation *ev)
{
    double Q[2], C[2][2], K[2][2], M[2][2];
    jm_sums sum = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    jm_lines lines;
    int i, j;
    ev->pose = pose_of(k, q);
    point_motion(k, &ev->pose, k->data->com, &ev->com);
    velocity_bias(&ev->pose, qd, &ev->com);
    generalized_forces(k, st, &ev->com, q, qd, Q, C, K);
    point_motion(k, &ev->pose, k->data->damping_point, &ev->damped);
    point_motion(k, &ev->pose, k->external_force_point, &ev->loaded);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        point_motion(k, &ev->pose, k->muscle[i].jaw_point, &ev->attachment[i]);
        muscle_line(&k->muscle[i], &ev->attachment[i], qd, &ev->pull[i], &lines.length[i], &lines.inverse_length[i],
                    &lines.speed[i]);
    }
    for (i = 0; i < JM_MUSCLE_COUNT; i++) fiber_kinematics(&k->muscle[i], lines.length[i], lines.speed[i], &lines, i);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        tension(k, &k->muscle[i], activation[i], st->excitation[i] > 0.0, &lines, i, &ev->pull[i]);
    }
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        add_pull(&ev->attachment[i], &ev->pull[i], lines.inverse_length[i], ev->pose.drop_curvature, qd, &sum);
    }
    add_jaw_damping(st, &ev->damped, ev->pose.drop_curvature, qd, &sum);
    add_external_force(&ev->loaded, st->external_force, ev->pose.drop_curvature, &sum);
    add_sums(&sum, Q, C, K);
    mass_matrix(k, &ev->com, M);
    invert2(&M[0][0], &ev->inverse_mass[0][0]);
    multiply2(&ev->inverse_mass[0][0], Q, ev->qdd);
    add_mass_and_gravity(k, st, ev, ev->qdd, K);
    for (i = 0; i < 2; i++) {
        for (j = 0; j < 2; j++) {
            ev->damping[i][j] = ev->inverse_mass[i][0] * C[0][j] + ev->inverse_mass[i][1] * C[1][j];
            ev->stiffness[i][j] = ev->inverse_mass[i][0] * K[0][j] + ev->inverse_mass[i][1] * K[1][j];
        }
    }
}

/* d qdd for the activation changes `change`: M^-1 sum_i g_i dF_i/da_i change_i. */
static void activation_effect(const jm_evaluation *ev, const double change[], double effect[2])
{
    double Q[2] = {0.0, 0.0};
    int i;
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        double f = ev->pull[i].force_slope_activation * change[i];
        Q[0] += ev->pull[i].arm[0] * f;
        Q[1] += ev->pull[i].arm[1] * f;
    }
    multiply2(&ev->inverse_mass[0][0], Q, effect);
}

/* Solves (I - gamma h A) k = r for the mechanical block A = [[0, I], [K, D]]. */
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
    solve2(&A[0][0], b, kv);
    for (i = 0; i < 2; i++) kq[i] = rq[i] + gh * kv[i];
}

static void remember(jm_state *st, const jm_evaluation *start, double h)
{
    memcpy(st->previous_q, st->q, sizeof(st->q));
    memcpy(st->previous_qd, st->qd, sizeof(st->qd));
    memcpy(st->previous_qdd, start->qdd, sizeof(start->qdd));
    memcpy(st->previous_activation, st->activation, sizeof(st->activation));
    st->previous_step = h;
}

/* One ROS2 step from the evaluation `first` at the current state; `second` is scratch. */
static void ros2_substep(const jm_constants *k, jm_state *st, const jm_evaluation *first, jm_evaluation *second,
                         double h)
{
    double k1q[2], k1v[2], k2q[2], k2v[2], r2q[2], r2v[2], q[2], qd[2];
    double k1a[JM_MUSCLE_COUNT], a[JM_MUSCLE_COUNT], w[JM_MUSCLE_COUNT], gh = JM_GAMMA * h, rate, slope;
    int i;
    solve_mechanics(first, gh, st->qd, first->qdd, k1q, k1v);
    for (i = 0; i < 2; i++) {
        q[i] = st->q[i] + h * k1q[i];
        qd[i] = st->qd[i] + h * k1v[i];
    }
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        activation_rate(&k->muscle[i], st->excitation[i], st->activation[i], &rate, &slope);
        w[i] = 1.0 - gh * slope;
        k1a[i] = rate / w[i];
        a[i] = st->activation[i] + h * k1a[i];
    }
    evaluate(k, st, q, qd, a, second);
    for (i = 0; i < 2; i++) {
        r2q[i] = qd[i] - 2.0 * k1q[i];
        r2v[i] = second->qdd[i] - 2.0 * k1v[i];
    }
    solve_mechanics(first, gh, r2q, r2v, k2q, k2v);
    remember(st, first, h);
    for (i = 0; i < 2; i++) {
        st->q[i] += h * (1.5 * k1q[i] + 0.5 * k2q[i]);
        st->qd[i] += h * (1.5 * k1v[i] + 0.5 * k2v[i]);
    }
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        activation_rate(&k->muscle[i], st->excitation[i], a[i], &rate, &slope);
        st->activation[i] += h * (1.5 * k1a[i] + 0.5 * (rate - 2.0 * k1a[i]) / w[i]);
    }
}

/* Activation changes of one BDF2 substep; `beyond` gets a_n+1 - a* (see the file comment). */
static void bdf2_activations(const jm_constants *k, const jm_state *st, double h, double w, double alpha, double c,
                             double change[], double beyond[])
{
    double rate, slope, history;
    int i;
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        history = st->activation[i] - st->previous_activation[i];
        change[i] = beyond[i] = 0.0;
        if (history == 0.0 && st->excitation[i] == clamp(st->activation[i], k->muscle[i].minimum_activation, 1.0)) {
            continue;  /* at rest: the rate is zero */
        }
        activation_rate(&k->muscle[i], st->excitation[i], st->activation[i] + w * history, &rate, &slope);
        change[i] = (c * history + h * (rate - w * slope * history)) / (alpha - h * slope);
        beyond[i] = change[i] - w * history;
    }
}

/* One linearly implicit variable-step BDF2 substep from the evaluation `start` at the current state. */
static void bdf2_substep(const jm_constants *k, jm_state *st, const jm_evaluation *start, double h)
{
    double w = h / st->previous_step, alpha = (1.0 + 2.0 * w) / (1.0 + w), c = w * w / (1.0 + w);
    double change[JM_MUSCLE_COUNT], beyond[JM_MUSCLE_COUNT], effect[2], p[2], lag[2], Kp[2], Cd[2];
    double Dq[2], Dv[2], rhs[2], A[2][2], dq[2], dv[2];
    int i, j;
    bdf2_activations(k, st, h, w, alpha, c, change, beyond);
    activation_effect(start, beyond, effect);
    for (i = 0; i < 2; i++) {
        Dq[i] = st->q[i] - st->previous_q[i];
        Dv[i] = st->qd[i] - st->previous_qd[i];
        p[i] = (c * Dq[i] + h * st->qd[i]) / alpha;
        lag[i] = p[i] - w * Dq[i];
    }
    multiply2(&start->stiffness[0][0], lag, Kp);
    multiply2(&start->damping[0][0], Dv, Cd);
    for (i = 0; i < 2; i++) {
        double extrapolated = start->qdd[i] + w * (start->qdd[i] - st->previous_qdd[i]);
        rhs[i] = c * Dv[i] + h * (extrapolated + Kp[i] - w * Cd[i] + effect[i]);
        for (j = 0; j < 2; j++) {
            A[i][j] = (i == j ? alpha : 0.0) - h * start->damping[i][j] - h * h / alpha * start->stiffness[i][j];
        }
    }
    solve2(&A[0][0], rhs, dv);
    for (i = 0; i < 2; i++) dq[i] = p[i] + h / alpha * dv[i];
    remember(st, start, h);
    for (i = 0; i < 2; i++) {
        st->q[i] += dq[i];
        st->qd[i] += dv[i];
    }
    for (i = 0; i < JM_MUSCLE_COUNT; i++) st->activation[i] += change[i];
}

static int state_is_finite(const jm_state *st)
{
    int i, finite = isfinite(st->q[0]) && isfinite(st->q[1]) && isfinite(st->qd[0]) && isfinite(st->qd[1]);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) finite &= isfinite(st->activation[i]) != 0;
    return finite;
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

/* The working constants from the parameters of the state (after any change of a fixed parameter). */
void jm_model_derive(jm_model *model)
{
    const jm_parameters *p = &model->state.parameters;
    jm_constants *k = &model->constants;
    int i;
    k->data = &JM_DATA;
    k->path = path_of(p);
    k->opening = p->opening;
    k->protrusion = p->protrusion;
    memcpy(k->external_force_point, p->external_force_point, sizeof(k->external_force_point));
    for (i = 0; i < JM_MUSCLE_COUNT; i++) derive_muscle(&JM_DATA.muscle[i], &p->muscle[i], &k->muscle[i]);
    model->outputs_valid = 0;
}

/* A fresh instance: default parameters, the initial state, time 0, no inputs. */
void jm_model_reset(jm_model *model)
{
    memset(model, 0, sizeof(*model));
    model->state.parameters = JM_DEFAULT_PARAMETERS;
    jm_model_derive(model);
    jm_model_start(model);
}

/* Sets the initial state from the parameters (ICP at rest, no integrator history); keeps the time. */
void jm_model_start(jm_model *model)
{
    int i;
    model->state.q[0] = model->state.q[1] = 0.0;
    model->state.qd[0] = model->state.qd[1] = 0.0;
    for (i = 0; i < JM_MUSCLE_COUNT; i++) model->state.activation[i] = model->state.parameters.initial_activation;
    model->state.previous_step = 0.0;
    model->outputs_valid = 0;
}

/* How many equal substeps no longer than the internal step a step of `step` seconds takes. */
double jm_model_substeps(const jm_model *model, double step)
{
    double count = ceil(step / model->state.parameters.internal_step - 1e-9);
    return count < 1.0 ? 1.0 : count;
}

/* Advances from the time `from` (the state's, as the caller has checked) by `step` seconds in
 * equal substeps no longer than the internal step; the time is then from + step. The state is
 * left unchanged if that takes more than max_substeps substeps or the result would not be finite. */
jm_advance_result jm_model_advance(jm_model *model, double from, double step)
{
    const jm_constants *k = &model->constants;
    jm_state *st = &model->state;
    jm_state before;
    jm_evaluation scratch[2];
    const jm_evaluation *start;
    double substeps = jm_model_substeps(model, step), h;
    long count, i;
    if (substeps > st->parameters.max_substeps) return JM_TOO_MANY_SUBSTEPS;
    memcpy(&before, st, JM_MOTION_SIZE);
    count = (long)substeps;
    h = step / count;
    for (i = 0; i < count; i++) {
        if (i == 0 && model->outputs_valid) {
            start = &model->evaluation;
        } else {
            evaluate(k, st, st->q, st->qd, st->activation, &scratch[0]);
            start = &scratch[0];
        }
        if (st->previous_step > 0.0 && h <= JM_MAX_STEP_RATIO * st->previous_step) bdf2_substep(k, st, start, h);
        else ros2_substep(k, st, start, &scratch[1], h);
    }
    if (!state_is_finite(st)) {
        memcpy(st, &before, JM_MOTION_SIZE);
        return JM_NOT_FINITE;
    }
    st->time = from + step;
    model->outputs_valid = 0;
    return JM_ADVANCED;
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Subtracts the jaw damping wrench (force at the damped point, torque) from force and moment
 * (about the COM). */
static void remove_damping(const jm_state *st, const jm_evaluation *ev, double force[3], double moment[3])
{
    double v[2], pull[3], arm[3], m_pull[3];
    int j;
    damped_velocity(&ev->damped, st->qd, v);
    pull[0] = -st->parameters.translational_damping * v[0];
    pull[1] = -st->parameters.translational_damping * v[1];
    pull[2] = 0.0;
    for (j = 0; j < 3; j++) {
        arm[j] = ev->damped.position[j] - ev->com.position[j];
        force[j] -= pull[j];
    }
    cross(arm, pull, m_pull);
    for (j = 0; j < 3; j++) moment[j] -= m_pull[j];
    moment[2] -= st->parameters.rotational_damping * st->qd[0];  /* torque -d_r omega, omega_z = -qd0 */
}

/* Subtracts the external force (at its jaw point) from force and moment (about the COM). */
static void remove_external_force(const jm_state *st, const jm_evaluation *ev, double force[3], double moment[3])
{
    double arm[3], m_push[3];
    int j;
    for (j = 0; j < 3; j++) {
        arm[j] = ev->loaded.position[j] - ev->com.position[j];
        force[j] -= st->external_force[j];
    }
    cross(arm, st->external_force, m_push);
    for (j = 0; j < 3; j++) moment[j] -= m_push[j];
}

/* Wrench of the TMJ on the jaw (constraint plus coordinate laws; not the jaw damping nor the
 * external force, which act on the jaw from outside the joint): force, moment about the COM. */
static void constraint_wrench(const jm_constants *k, const jm_state *st, const jm_evaluation *ev,
                              double force[3], double moment[3])
{
    double accel[3], arm[3], pull[3], m_pull[3], r_xz, r_yz, wz = -st->qd[0], az = -ev->qdd[0];
    int i, j;
    for (j = 0; j < 2; j++) {
        accel[j] = ev->com.jacobian[j][0] * ev->qdd[0] + ev->com.jacobian[j][1] * ev->qdd[1] + ev->com.bias[j];
    }
    accel[2] = 0.0;
    r_xz = ev->pose.cos_q * k->data->inertia_xz + ev->pose.sin_q * k->data->inertia_yz;
    r_yz = -ev->pose.sin_q * k->data->inertia_xz + ev->pose.cos_q * k->data->inertia_yz;
    for (j = 0; j < 3; j++) force[j] = k->data->mass * (accel[j] - st->parameters.gravity * k->data->gravity_direction[j]);
    moment[0] = r_xz * az - wz * wz * r_yz;
    moment[1] = r_yz * az + wz * wz * r_xz;
    moment[2] = k->data->inertia_zz * az;
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        for (j = 0; j < 3; j++) {
            pull[j] = ev->pull[i].force * ev->pull[i].direction[j];
            arm[j] = ev->attachment[i].position[j] - ev->com.position[j];
            force[j] -= pull[j];
        }
        cross(arm, pull, m_pull);
        for (j = 0; j < 3; j++) moment[j] -= m_pull[j];
    }
    remove_damping(st, ev, force, moment);
    remove_external_force(st, ev, force, moment);
}

/* The TMJ wrench as two forces at the condyles: they sum to its force, their moments about
 * the joint centre equal its moment perpendicular to the intercondylar axis (z), and they
 * share the force along that axis equally. The moment about z is not represented. */
static void split_between_condyles(const jm_constants *k, const jm_evaluation *ev, const double force[3],
                                   const double moment_com[3], jm_outputs *out)
{
    double centre[3], arm[3], shift[3], moment[3], difference[3];
    double half_width = 0.5 * (k->data->right_condyle[2] - k->data->left_condyle[2]);
    int j;
    centre[0] = k->data->centre[0] + ev->pose.travel;
    centre[1] = k->data->centre[1] + ev->pose.drop;
    centre[2] = k->data->centre[2];
    for (j = 0; j < 3; j++) arm[j] = ev->com.position[j] - centre[j];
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

/* Outputs at the current state; the TMJ forces are computed by jm_model_reactions only. */
const jm_outputs *jm_model_outputs(jm_model *model)
{
    const jm_constants *k = &model->constants;
    jm_state *st = &model->state;
    jm_outputs *out = &model->outputs;
    jm_evaluation *ev = &model->evaluation;
    jm_point incisor;
    int i;
    if (model->outputs_valid) return out;
    evaluate(k, st, st->q, st->qd, st->activation, ev);
    point_motion(k, &ev->pose, k->data->incisor, &incisor);
    memcpy(out->incisor, incisor.position, sizeof(out->incisor));
    memcpy(out->qdd, ev->qdd, sizeof(out->qdd));
    for (i = 0; i < JM_MUSCLE_COUNT; i++) {
        out->muscle_force[i] = ev->pull[i].force;
        out->activation[i] = clamp(st->activation[i], k->muscle[i].minimum_activation, 1.0);
    }
    model->outputs_valid = 1;
    model->reactions_valid = 0;
    return out;
}

const jm_outputs *jm_model_reactions(jm_model *model)
{
    double force[3], moment[3];
    jm_outputs *out = &model->outputs;
    jm_model_outputs(model);
    if (model->reactions_valid) return out;
    constraint_wrench(&model->constants, &model->state, &model->evaluation, force, moment);
    split_between_condyles(&model->constants, &model->evaluation, force, moment, out);
    model->reactions_valid = 1;
    return out;
}
