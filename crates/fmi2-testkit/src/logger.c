/* A real printf-style FMI 2.0 logger for tests: formats the variadic arguments with
 * vsnprintf (as a C master would) and forwards the result to a sink written in Rust. */
#include <stdarg.h>
#include <stdio.h>

typedef void (*fmi2_testkit_sink)(void *ctx, const char *instance, int status,
                                  const char *category, const char *format,
                                  const char *message);

typedef struct {
    fmi2_testkit_sink sink;
    void *ctx;
} fmi2_testkit_env;

void fmi2_testkit_logger(void *env, const char *instance, int status, const char *category,
                         const char *format, ...) {
    char buf[16384];
    va_list ap;
    va_start(ap, format);
    vsnprintf(buf, sizeof buf, format ? format : "", ap);
    va_end(ap);
    fmi2_testkit_env *e = (fmi2_testkit_env *)env;
    if (e && e->sink) {
        e->sink(e->ctx, instance ? instance : "(null)", status, category ? category : "(null)",
                format ? format : "(null)", buf);
    }
}
