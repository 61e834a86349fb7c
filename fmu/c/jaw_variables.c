/* Reads and writes the FMU variables by value reference; checks every value written. */
#include <math.h>
#include <stdio.h>
#include "jaw_variables.h"

static int in_block(unsigned int reference, unsigned int first, unsigned int count)
{
    return reference >= first && reference < first + count;
}

static int get_vector(const jm_outputs *out, unsigned int reference, double *value)
{
    if (in_block(reference, JM_VR_INCISOR, 3)) *value = out->incisor[reference - JM_VR_INCISOR];
    else if (in_block(reference, JM_VR_LEFT_FORCE, 3)) *value = out->left_force[reference - JM_VR_LEFT_FORCE];
    else if (in_block(reference, JM_VR_RIGHT_FORCE, 3)) *value = out->right_force[reference - JM_VR_RIGHT_FORCE];
    else if (in_block(reference, JM_VR_ACTIVATION, JM_MUSCLE_COUNT)) *value = out->activation[reference - JM_VR_ACTIVATION];
    else if (in_block(reference, JM_VR_FORCE, JM_MUSCLE_COUNT)) *value = out->muscle_force[reference - JM_VR_FORCE];
    else return -1;
    return 0;
}

static int get_state_value(const jm_state *st, unsigned int reference, double *value)
{
    switch (reference) {
    case JM_VR_TIME: *value = st->time; return 0;
    case JM_VR_GRAVITY: *value = st->gravity; return 0;
    case JM_VR_TRANSLATIONAL_DAMPING: *value = st->translational_damping; return 0;
    case JM_VR_ROTATIONAL_DAMPING: *value = st->rotational_damping; return 0;
    case JM_VR_INTERNAL_STEP: *value = st->internal_step; return 0;
    case JM_VR_INITIAL_ACTIVATION: *value = st->initial_activation; return 0;
    case JM_VR_OPENING: *value = st->q[0]; return 0;
    case JM_VR_PROTRUSION: *value = st->q[1]; return 0;
    case JM_VR_OPENING_SPEED: *value = st->qd[0]; return 0;
    case JM_VR_PROTRUSION_SPEED: *value = st->qd[1]; return 0;
    default: break;
    }
    if (in_block(reference, JM_VR_EXCITATION, JM_MUSCLE_COUNT)) {
        *value = st->excitation[reference - JM_VR_EXCITATION];
        return 0;
    }
    return -1;
}

int jm_get_real(jm_model *model, unsigned int reference, double *value)
{
    int reaction = in_block(reference, JM_VR_LEFT_FORCE, 3) || in_block(reference, JM_VR_RIGHT_FORCE, 3);
    if (get_state_value(&model->state, reference, value) == 0) return 0;
    return get_vector(reaction ? jm_model_reactions(model) : jm_model_outputs(model), reference, value);
}

static jm_set_result set_excitation(jm_model *model, unsigned int index, double value, char *message, size_t size)
{
    const char *name = JM_CONSTANTS.muscle[index].name;
    double clamped = value < 0.0 ? 0.0 : (value > 1.0 ? 1.0 : value);
    /* The evaluation of the dynamics depends on an excitation only through whether it is positive. */
    if ((clamped > 0.0) != (model->state.excitation[index] > 0.0)) model->outputs_valid = 0;
    model->state.excitation[index] = clamped;
    if (clamped == value) return JM_SET_OK;
    snprintf(message, size, "excitation %s = %g is outside [0, 1]; clamped to %g", name, value, clamped);
    return JM_SET_CLAMPED;
}

static jm_set_result reject(char *message, size_t size, const char *what, double value)
{
    snprintf(message, size, "%s = %g rejected", what, value);
    return JM_SET_REJECTED;
}

static jm_set_result set_parameter(jm_state *st, unsigned int reference, double value, jm_phase phase,
                                   char *message, size_t size)
{
    int before_start = phase != JM_PHASE_STEPPING;
    switch (reference) {
    case JM_VR_GRAVITY: st->gravity = value; return JM_SET_OK;
    case JM_VR_TRANSLATIONAL_DAMPING:
        if (value < 0.0) return reject(message, size, "translational_damping (must be >= 0)", value);
        st->translational_damping = value;
        return JM_SET_OK;
    case JM_VR_ROTATIONAL_DAMPING:
        if (value < 0.0) return reject(message, size, "rotational_damping (must be >= 0)", value);
        st->rotational_damping = value;
        return JM_SET_OK;
    case JM_VR_INTERNAL_STEP:
        if (!before_start || value <= 0.0) return reject(message, size, "internal_step (> 0, before initialization ends)", value);
        st->internal_step = value;
        return JM_SET_OK;
    case JM_VR_INITIAL_ACTIVATION:
        if (!before_start || value < 0.0 || value > 1.0) return reject(message, size, "initial_activation (in [0, 1], before initialization ends)", value);
        st->initial_activation = value;
        return JM_SET_OK;
    default:
        snprintf(message, size, "value reference %u is not settable", reference);
        return JM_SET_REJECTED;
    }
}

jm_set_result jm_set_real(jm_model *model, unsigned int reference, double value, jm_phase phase,
                          char *message, size_t size)
{
    jm_set_result result;
    if (!isfinite(value)) {
        if (in_block(reference, JM_VR_EXCITATION, JM_MUSCLE_COUNT)) {
            snprintf(message, size, "excitation %s: non-finite value %g rejected",
                     JM_CONSTANTS.muscle[reference - JM_VR_EXCITATION].name, value);
        } else {
            snprintf(message, size, "value reference %u: non-finite value %g rejected", reference, value);
        }
        return JM_SET_REJECTED;
    }
    if (in_block(reference, JM_VR_EXCITATION, JM_MUSCLE_COUNT)) {
        return set_excitation(model, reference - JM_VR_EXCITATION, value, message, size);
    }
    result = set_parameter(&model->state, reference, value, phase, message, size);
    if (result == JM_SET_OK) model->outputs_valid = 0;
    return result;
}
