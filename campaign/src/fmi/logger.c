/* The FMI 2.0 logger an importer hands an FMU is printf-like and C-variadic, which
 * stable Rust cannot define: this formats the message and passes it on to the
 * importer's Rust side (attitude_campaign_fmi2_message, in src/fmi/api.rs). */
#include <stdarg.h>
#include <stdio.h>

void attitude_campaign_fmi2_message(void *environment, int status, const char *category, const char *message);

void attitude_campaign_fmi2_logger(void *environment, const char *instance, int status, const char *category,
                                   const char *message, ...) {
    char text[2048];
    va_list args;
    (void)instance;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "", args);
    va_end(args);
    attitude_campaign_fmi2_message(environment, status, category, text);
}
