/* The FMI 2.0 logger callback of an importer. fmi2CallbackLogger is variadic
 * (printf-style), which stable Rust cannot define, so it lives here: it formats the
 * message with vsnprintf exactly as a C master does and hands the text, with the raw
 * arguments (any of which may be NULL), to a sink written in Rust. */
#include <stdarg.h>
#include <stdio.h>

typedef void (*fmi2_import_sink)(void *ctx, const char *instance, int status,
                                 const char *category, const char *format,
                                 const char *message);

typedef struct {
    fmi2_import_sink sink;
    void *ctx;
} fmi2_import_log_env;

void fmi2_import_logger(void *env, const char *instance, int status, const char *category,
                        const char *format, ...) {
    char buf[16384];
    va_list ap;
    va_start(ap, format);
    vsnprintf(buf, sizeof buf, format ? format : "", ap);
    va_end(ap);
    fmi2_import_log_env *e = (fmi2_import_log_env *)env;
    if (e && e->sink) {
        e->sink(e->ctx, instance, status, category, format, buf);
    }
}
