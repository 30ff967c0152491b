/* A real C-variadic fmi2CallbackLogger for the Rust integration tests of fmu/.
 *
 * Stable Rust cannot define a C-variadic function, so this shim formats the
 * message with vsnprintf, exactly as an importer would, and hands the result to a
 * plain (non-variadic) Rust callback. componentEnvironment must point to a
 * struct capture_sink; its magic number proves the FMU passed it back unchanged.
 */

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#define CAPTURE_MAGIC 0x4341505455524531ULL /* "CAPTURE1" */

typedef void (*capture_fn)(void *context, const char *instanceName, int status,
                           const char *category, const char *message);

struct capture_sink {
    unsigned long long magic;
    capture_fn sink;
    void *context;
};

void capture_logger(void *componentEnvironment, const char *instanceName, int status,
                    const char *category, const char *message, ...)
{
    struct capture_sink *s = componentEnvironment;
    char text[8192];
    va_list args;

    if (s == NULL || s->magic != CAPTURE_MAGIC) {
        fprintf(stderr, "capture_logger: componentEnvironment %p was not passed back unchanged\n",
                componentEnvironment);
        abort();
    }
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    s->sink(s->context, instanceName, status, category, text);
}
