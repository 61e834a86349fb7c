/* Value references of the jaw FMU, shared by the FMI 2 and FMI 3 layers. */
#ifndef JAW_VARIABLES_H
#define JAW_VARIABLES_H

#include "jaw_model.h"

typedef enum { JM_SET_OK = 0, JM_SET_CLAMPED = 1, JM_SET_REJECTED = 2 } jm_set_result;

/* Phases in which a variable may be set. */
typedef enum { JM_PHASE_INSTANTIATED, JM_PHASE_INITIALIZATION, JM_PHASE_STEPPING } jm_phase;

int jm_get_real(jm_model *model, unsigned int reference, double *value);
jm_set_result jm_set_real(jm_model *model, unsigned int reference, double value, jm_phase phase,
                          char *message, size_t message_size);

#endif
