/* Prints the size of every wire struct of attitude_plant.h and the offset of every
 * field, one "struct.field offset" per line, for tests/c_abi.rs to compare with
 * ipc/src/payload.rs. */
#include <stddef.h>
#include <stdio.h>

#include "attitude_plant.h"

#define SIZE(s) printf("%s.size %zu\n", #s, sizeof(s))
#define FIELD(s, f) printf("%s.%s %zu\n", #s, #f, offsetof(s, f))

int main(void) {
    SIZE(attitude_wake);
    FIELD(attitude_wake, wake);
    FIELD(attitude_wake, reserved);
    FIELD(attitude_wake, client_tag);
    SIZE(attitude_wire_named_value);
    FIELD(attitude_wire_named_value, name);
    FIELD(attitude_wire_named_value, value);
    SIZE(attitude_step_request);
    FIELD(attitude_step_request, version);
    FIELD(attitude_step_request, kind);
    FIELD(attitude_step_request, seq);
    FIELD(attitude_step_request, handle);
    FIELD(attitude_step_request, t_start_s);
    FIELD(attitude_step_request, h_s);
    FIELD(attitude_step_request, deadline_ns);
    FIELD(attitude_step_request, n_inputs);
    FIELD(attitude_step_request, reserved);
    FIELD(attitude_step_request, wake);
    FIELD(attitude_step_request, inputs);
    SIZE(attitude_step_response);
    FIELD(attitude_step_response, version);
    FIELD(attitude_step_response, status);
    FIELD(attitude_step_response, seq);
    FIELD(attitude_step_response, handle);
    FIELD(attitude_step_response, t_s);
    FIELD(attitude_step_response, kind);
    FIELD(attitude_step_response, n_outputs);
    FIELD(attitude_step_response, served);
    FIELD(attitude_step_response, work_steps);
    FIELD(attitude_step_response, work_budget_steps);
    FIELD(attitude_step_response, outputs);
    FIELD(attitude_step_response, message);
    SIZE(attitude_control_request);
    FIELD(attitude_control_request, version);
    FIELD(attitude_control_request, kind);
    FIELD(attitude_control_request, seq);
    FIELD(attitude_control_request, handle);
    FIELD(attitude_control_request, h_s);
    FIELD(attitude_control_request, rtol);
    FIELD(attitude_control_request, deadline_ns);
    FIELD(attitude_control_request, wake);
    FIELD(attitude_control_request, n_overrides);
    FIELD(attitude_control_request, n_values);
    FIELD(attitude_control_request, n_handles);
    FIELD(attitude_control_request, index);
    FIELD(attitude_control_request, model);
    FIELD(attitude_control_request, handles);
    FIELD(attitude_control_request, start_times_s);
    FIELD(attitude_control_request, overrides);
    FIELD(attitude_control_request, values);
    SIZE(attitude_control_response);
    FIELD(attitude_control_response, version);
    FIELD(attitude_control_response, status);
    FIELD(attitude_control_response, seq);
    FIELD(attitude_control_response, handle);
    FIELD(attitude_control_response, t_s);
    FIELD(attitude_control_response, served);
    FIELD(attitude_control_response, kind);
    FIELD(attitude_control_response, n_values);
    FIELD(attitude_control_response, n_parameters);
    FIELD(attitude_control_response, n_inputs);
    FIELD(attitude_control_response, n_states);
    FIELD(attitude_control_response, n_outputs);
    FIELD(attitude_control_response, n_handles);
    FIELD(attitude_control_response, truncated);
    FIELD(attitude_control_response, work_steps);
    FIELD(attitude_control_response, work_budget_steps);
    FIELD(attitude_control_response, statuses);
    FIELD(attitude_control_response, times_s);
    FIELD(attitude_control_response, names);
    FIELD(attitude_control_response, types);
    FIELD(attitude_control_response, values);
    FIELD(attitude_control_response, message);
    printf("ATTITUDE_PROTOCOL_VERSION %d\n", ATTITUDE_PROTOCOL_VERSION);
    printf("ATTITUDE_MAX_INPUTS %d\nATTITUDE_MAX_OUTPUTS %d\nATTITUDE_MAX_VARIABLES %d\n", ATTITUDE_MAX_INPUTS,
           ATTITUDE_MAX_OUTPUTS, ATTITUDE_MAX_VARIABLES);
    printf("ATTITUDE_MAX_OVERRIDES %d\nATTITUDE_MAX_BATCH %d\nATTITUDE_MAX_BULK_VALUES %d\n", ATTITUDE_MAX_OVERRIDES,
           ATTITUDE_MAX_BATCH, ATTITUDE_MAX_BULK_VALUES);
    printf("ATTITUDE_NAME_LEN %d\nATTITUDE_MESSAGE_LEN %d\n", ATTITUDE_NAME_LEN, ATTITUDE_MESSAGE_LEN);
    printf("ATTITUDE_VARIABLE_REAL %d\nATTITUDE_VARIABLE_INTEGER %d\nATTITUDE_VARIABLE_BOOLEAN %d\n", ATTITUDE_VARIABLE_REAL,
           ATTITUDE_VARIABLE_INTEGER, ATTITUDE_VARIABLE_BOOLEAN);
    return 0;
}
