/*
 * attitude_plant.h: the C client of the attitude plant server (iceoryx2 0.10),
 * implemented by libattitude_ipc.so, which `cargo build -p attitude-ipc` builds.
 *
 * A controller connects, creates a plant of a catalog model (the reply carries the
 * variable layout by name: parameters, inputs, states, outputs), steps it in
 * lockstep, and may save, restore, reset, batch-step and destroy it. Every call has
 * a deadline; every failing call returns a nonzero status and, when `err` is not
 * NULL, one sentence saying what went wrong. Status 1..17 are the server's
 * (ATTITUDE_STATUS_*), 100..105 the library's (ATTITUDE_ERROR_*).
 *
 * Steps are idempotent (protocol version 3): each starts from the plant time of its
 * last reply (attitude_plant_time). After a failed call (ATTITUDE_ERROR_DEADLINE,
 * say) just step again: if the lost request was carried out after all, the step is
 * refused with ATTITUDE_STATUS_WRONG_START_TIME and the plant object takes the time
 * and outputs the server has (it is resynced), so no step is taken twice. A request
 * the server takes up after its deadline is dropped, changing nothing.
 *
 *   attitude_client_options o; attitude_client_options_default(&o);
 *   attitude_client *c; attitude_plant *p; attitude_error e;
 *   if (attitude_client_connect(&o, &c, &e)) { puts(e.message); return 1; }
 *   attitude_plant_create(c, "RigidSpacecraft", NULL, 0, 0.0, &p, &e);
 *   int mx = attitude_plant_index(p, ATTITUDE_GROUP_INPUTS, "M_x");
 *   double u[3] = {0}; u[mx] = 1.0;
 *   attitude_plant_step(c, p, u, 3, 0.01, &e);
 *   const double *y = attitude_plant_outputs(p);
 *
 * The wire constants and structs (marked, near the top and at the end) are generated
 * from ipc/src/payload.rs by the tests, which fail on any difference; the structs are
 * only needed for attitude_client_raw_*.
 * A client is one connection, used from one thread at a time (so is a plant): a call
 * on an object another thread is using returns ATTITUDE_ERROR_ARGUMENT at once.
 * A call on an object that was freed, and a second free, return
 * ATTITUDE_ERROR_ARGUMENT (with a sentence saying it was freed, where the call takes
 * `err`) for the last 4096 freed objects of each kind; a call on an object freed
 * longer ago, or on a pointer that never was one, is undefined, as after free().
 * Counts beyond the protocol's limits are refused before a buffer is read.
 */
#ifndef ATTITUDE_PLANT_H
#define ATTITUDE_PLANT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* BEGIN wire constants: generated from ipc/src/payload.rs by ipc/tests/wire_layout.rs */
/* Server statuses (enum Status). */
#define ATTITUDE_STATUS_OK 0
#define ATTITUDE_STATUS_WRONG_VERSION 1
#define ATTITUDE_STATUS_UNKNOWN_KIND 2
#define ATTITUDE_STATUS_UNKNOWN_MODEL 3
#define ATTITUDE_STATUS_UNKNOWN_PLANT 4
#define ATTITUDE_STATUS_INVALID_ARGUMENT 5
#define ATTITUDE_STATUS_UNKNOWN_VARIABLE 6
#define ATTITUDE_STATUS_INVALID_PARAMETERS 7
#define ATTITUDE_STATUS_INVALID_STATE 8
#define ATTITUDE_STATUS_STEP_FAILED 9
#define ATTITUDE_STATUS_TOO_MANY_PLANTS 10
#define ATTITUDE_STATUS_MODEL_TOO_LARGE 11
#define ATTITUDE_STATUS_INTERNAL 12
#define ATTITUDE_STATUS_TOO_MUCH_WORK 13
#define ATTITUDE_STATUS_INVALID_SNAPSHOT 14
#define ATTITUDE_STATUS_WRONG_START_TIME 15
#define ATTITUDE_STATUS_EXPIRED 16
#define ATTITUDE_STATUS_PLANT_BUSY 17
/* Step request kinds (enum StepKind) and control request kinds (enum ControlKind). */
#define ATTITUDE_STEP_KIND_STEP 1
#define ATTITUDE_STEP_KIND_SET_INPUTS 2
#define ATTITUDE_STEP_KIND_GET_OUTPUTS 3
#define ATTITUDE_CONTROL_KIND_CREATE 1
#define ATTITUDE_CONTROL_KIND_DESTROY 2
#define ATTITUDE_CONTROL_KIND_RESET 3
#define ATTITUDE_CONTROL_KIND_DESCRIBE 4
#define ATTITUDE_CONTROL_KIND_SAVE 5
#define ATTITUDE_CONTROL_KIND_RESTORE 6
#define ATTITUDE_CONTROL_KIND_BATCH_STEP 7
/* Wire limits and variable types (every value travels as a double: an Integer
 * holding an integral value, a Boolean 0 or 1). */
#define ATTITUDE_PROTOCOL_VERSION 3
#define ATTITUDE_MAX_INPUTS 32
#define ATTITUDE_MAX_OUTPUTS 128
#define ATTITUDE_MAX_VARIABLES 256
#define ATTITUDE_MAX_OVERRIDES 128
#define ATTITUDE_MAX_BATCH 64
#define ATTITUDE_MAX_BULK_VALUES 4096
#define ATTITUDE_NAME_LEN 32
#define ATTITUDE_MESSAGE_LEN 256
#define ATTITUDE_VARIABLE_REAL 0
#define ATTITUDE_VARIABLE_INTEGER 1
#define ATTITUDE_VARIABLE_BOOLEAN 2
/* END wire constants */
/* Library statuses (ipc/src/ffi.rs). */
#define ATTITUDE_ERROR_ARGUMENT 100
#define ATTITUDE_ERROR_DEADLINE 101
#define ATTITUDE_ERROR_SERVER_GONE 102
#define ATTITUDE_ERROR_TRANSPORT 103
#define ATTITUDE_ERROR_CONNECT 104
#define ATTITUDE_ERROR_PANIC 105

/* Groups for attitude_plant_count and attitude_plant_index. */
#define ATTITUDE_GROUP_PARAMETERS 0
#define ATTITUDE_GROUP_INPUTS 1
#define ATTITUDE_GROUP_STATES 2
#define ATTITUDE_GROUP_CALCULATED_OUTPUTS 3
#define ATTITUDE_GROUP_OUTPUTS 4 /* what a step returns: states, then calculated outputs */
#define ATTITUDE_GROUP_ALL 5

#define ATTITUDE_WAIT_BUSY_POLL 0
#define ATTITUDE_WAIT_BLOCKING 1
#define ATTITUDE_WAIT_HYBRID 2

typedef struct attitude_error {
    int status;                         /* 0, ATTITUDE_STATUS_* or ATTITUDE_ERROR_* */
    char message[ATTITUDE_MESSAGE_LEN]; /* one sentence, NUL-terminated UTF-8 */
} attitude_error;

typedef struct attitude_client_options {
    const char *service;     /* NULL: "attitude/plant" */
    const char *iox2_prefix; /* NULL: the user's own session */
    double deadline_s;       /* of one request, > 0 */
    double connect_timeout_s;
    int wait_mode; /* ATTITUDE_WAIT_* */
    double spin_s; /* hybrid: spin this long before blocking */
} attitude_client_options;

typedef struct attitude_named_value {
    const char *name; /* a parameter, state or input of the model */
    double value;     /* in its unit */
} attitude_named_value;

typedef struct attitude_client attitude_client;
typedef struct attitude_plant attitude_plant;

void attitude_client_options_default(attitude_client_options *options);
int attitude_client_connect(const attitude_client_options *options, attitude_client **out, attitude_error *err);
int attitude_client_free(attitude_client *client); /* 0, or ATTITUDE_ERROR_ARGUMENT: freed already, in use */

int attitude_plant_create(attitude_client *client, const char *model, const attitude_named_value *overrides,
                          size_t n_overrides, double rtol, attitude_plant **out, attitude_error *err);
/* Drives a plant another client created (a campaign's external controller is handed
 * ATTITUDE_PLANT and ATTITUDE_MODEL): the layout from the server, the time and outputs
 * from a GetOutputs request, the start values the model's. Free it with
 * attitude_plant_free; do not destroy it (it is its creator's). */
int attitude_plant_attach(attitude_client *client, uint64_t handle, const char *model, attitude_plant **out,
                          attitude_error *err);
int attitude_plant_free(attitude_plant *plant); /* as attitude_client_free */
size_t attitude_plant_count(const attitude_plant *plant, int group);
const char *attitude_plant_variable_name(const attitude_plant *plant, size_t index);
int attitude_plant_variable_type(const attitude_plant *plant, size_t index); /* -1 past the end */
int attitude_plant_index(const attitude_plant *plant, int group, const char *name);
const double *attitude_plant_outputs(const attitude_plant *plant);
const double *attitude_plant_start_values(const attitude_plant *plant);
double attitude_plant_time(const attitude_plant *plant);
uint64_t attitude_plant_handle(const attitude_plant *plant); /* on its server; 0 for NULL */

int attitude_plant_step(attitude_client *client, attitude_plant *plant, const double *inputs, size_t n_inputs,
                        double h_s, attitude_error *err);
int attitude_plant_get_outputs(attitude_client *client, attitude_plant *plant, attitude_error *err);
int attitude_plant_reset(attitude_client *client, attitude_plant *plant, attitude_error *err);
int attitude_plant_destroy(attitude_client *client, attitude_plant *plant, attitude_error *err);
int attitude_plant_save(attitude_client *client, attitude_plant *plant, double *words, size_t capacity,
                        size_t *n_words, attitude_error *err);
int attitude_plant_restore(attitude_client *client, attitude_plant *plant, const double *words, size_t n_words,
                           attitude_error *err);
int attitude_plant_batch_step(attitude_client *client, attitude_plant *const *plants, size_t n_plants,
                              const double *inputs, size_t n_inputs, double h_s, attitude_error *err);
const char *attitude_status_name(int status);

/* ---- The wire format, protocol version 3: ipc/src/payload.rs documents every field. ---- */

/* BEGIN wire structs: generated from ipc/src/payload.rs by ipc/tests/wire_layout.rs */
typedef struct attitude_wake {
    uint32_t wake;
    uint32_t reserved;
    uint64_t client_tag;
} attitude_wake;

typedef struct attitude_wire_named_value {
    uint8_t name[ATTITUDE_NAME_LEN];
    double value;
} attitude_wire_named_value;

typedef struct attitude_step_request {
    uint32_t version;
    uint32_t kind;
    uint64_t seq;
    uint64_t handle;
    double t_start_s;
    double h_s;
    uint64_t deadline_ns;
    uint32_t n_inputs;
    uint32_t reserved;
    attitude_wake wake;
    double inputs[ATTITUDE_MAX_INPUTS];
} attitude_step_request;

typedef struct attitude_step_response {
    uint32_t version;
    uint32_t status;
    uint64_t seq;
    uint64_t handle;
    double t_s;
    uint32_t kind;
    uint32_t n_outputs;
    uint64_t served;
    uint32_t work_steps;
    uint32_t work_budget_steps;
    double outputs[ATTITUDE_MAX_OUTPUTS];
    uint8_t message[ATTITUDE_MESSAGE_LEN];
} attitude_step_response;

typedef struct attitude_control_request {
    uint32_t version;
    uint32_t kind;
    uint64_t seq;
    uint64_t handle;
    double h_s;
    double rtol;
    uint64_t deadline_ns;
    attitude_wake wake;
    uint32_t n_overrides;
    uint32_t n_values;
    uint32_t n_handles;
    uint32_t index;
    uint8_t model[ATTITUDE_NAME_LEN];
    uint64_t handles[ATTITUDE_MAX_BATCH];
    double start_times_s[ATTITUDE_MAX_BATCH];
    attitude_wire_named_value overrides[ATTITUDE_MAX_OVERRIDES];
    double values[ATTITUDE_MAX_BULK_VALUES];
} attitude_control_request;

typedef struct attitude_control_response {
    uint32_t version;
    uint32_t status;
    uint64_t seq;
    uint64_t handle;
    double t_s;
    uint64_t served;
    uint32_t kind;
    uint32_t n_values;
    uint32_t n_parameters;
    uint32_t n_inputs;
    uint32_t n_states;
    uint32_t n_outputs;
    uint32_t n_handles;
    uint32_t truncated;
    uint32_t work_steps;
    uint32_t work_budget_steps;
    uint32_t statuses[ATTITUDE_MAX_BATCH];
    double times_s[ATTITUDE_MAX_BATCH];
    uint8_t names[ATTITUDE_MAX_VARIABLES][ATTITUDE_NAME_LEN];
    uint8_t types[ATTITUDE_MAX_VARIABLES];
    double values[ATTITUDE_MAX_BULK_VALUES];
    uint8_t message[ATTITUDE_MESSAGE_LEN];
} attitude_control_response;

#ifdef __cplusplus
static_assert(sizeof(attitude_step_request) == 328, "layout of payload.rs");
static_assert(sizeof(attitude_step_response) == 1336, "layout of payload.rs");
static_assert(sizeof(attitude_control_request) == 39024, "layout of payload.rs");
static_assert(sizeof(attitude_control_response) == 42320, "layout of payload.rs");
#else
_Static_assert(sizeof(attitude_step_request) == 328, "layout of payload.rs");
_Static_assert(sizeof(attitude_step_response) == 1336, "layout of payload.rs");
_Static_assert(sizeof(attitude_control_request) == 39024, "layout of payload.rs");
_Static_assert(sizeof(attitude_control_response) == 42320, "layout of payload.rs");
#endif
/* END wire structs */

int attitude_client_raw_step(attitude_client *client, const attitude_step_request *request,
                             attitude_step_response *response, attitude_error *err);
int attitude_client_raw_control(attitude_client *client, const attitude_control_request *request,
                                attitude_control_response *response, attitude_error *err);

#ifdef __cplusplus
}
#endif

#endif /* ATTITUDE_PLANT_H */
