/* The FMI 2.0 logger callback of the master. fmi2CallbackLogger is variadic
 * (printf-style), which stable Rust cannot define, so it lives here: it formats the
 * message with vsnprintf exactly as a C master does and hands the text to a Rust sink. */
#include <stdarg.h>
#include <stdio.h>

typedef void (*musclesim_sink)(void *ctx, const char *instance, int status,
                               const char *category, const char *message);

typedef struct {
    musclesim_sink sink;
    void *ctx;
} musclesim_log_env;

void musclesim_fmi2_logger(void *env, const char *instance, int status,
                           const char *category, const char *format, ...) {
    char buf[8192];
    va_list ap;
    va_start(ap, format);
    vsnprintf(buf, sizeof buf, format ? format : "", ap);
    va_end(ap);
    musclesim_log_env *e = (musclesim_log_env *)env;
    if (e && e->sink) {
        e->sink(e->ctx, instance ? instance : "", status, category ? category : "", buf);
    }
}
