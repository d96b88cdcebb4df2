#include "options.h"

#include <lpm/lpm.h>

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

program_options options_start(int argc, char **argv, const char *name, const char *usage) {
    program_options o = {argc, argv, 0, name, usage};
    return o;
}

const char *options_next(program_options *o) {
    if (o->at + 1 >= o->argc) return NULL;
    const char *arg = o->argv[++o->at];
    if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
        fputs(o->usage, stdout);
        printf("%s --list-parameters lists every scene parameter the library knows.\n", o->name);
        exit(0);
    }
    if (!strcmp(arg, "--list-parameters")) {
        options_list_parameters(stdout);
        exit(0);
    }
    return arg;
}

void options_list_parameters(FILE *out) {
    const size_t count = lpm_scene_parameter_count();
    fprintf(out, "%-34s %-8s %-20s %-28s %s\n", "parameter", "kind", "default", "allowed", "meaning");
    for (size_t i = 0; i < count; ++i) {
        const char *name, *kind, *default_value, *allowed, *description;
        if (lpm_scene_parameter_info(i, &name, &kind, &default_value, &allowed, &description) != LPM_OK) continue;
        fprintf(out, "%-34s %-8s %-20s %-28s %s\n", name, kind, default_value[0] ? default_value : "-",
                allowed, description);
    }
}

void options_fail(const program_options *o, const char *format, ...) {
    va_list args;
    va_start(args, format);
    fprintf(stderr, "%s: ", o->name);
    vfprintf(stderr, format, args);
    va_end(args);
    fprintf(stderr, "\n%s", o->usage);
    exit(2);
}

void options_unknown(const program_options *o) {
    if (options_is_option(o)) options_fail(o, "unknown option %s", o->argv[o->at]);
    options_fail(o, "unexpected argument %s", o->argv[o->at]);
}

int options_is_option(const program_options *o) {
    const char *arg = o->argv[o->at];
    return arg[0] == '-' && arg[1] != '\0';
}

const char *options_value(program_options *o) {
    const char *option = o->argv[o->at];
    if (o->at + 1 >= o->argc) options_fail(o, "%s needs a value", option);
    return o->argv[++o->at];
}

long options_long(program_options *o, long min, long max) {
    const char *option = o->argv[o->at], *text = options_value(o);
    char *end = NULL;
    errno = 0;
    const long value = strtol(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || value < min || value > max)
        options_fail(o, "%s takes a whole number from %ld to %ld, not '%s'", option, min, max, text);
    return value;
}

unsigned long long options_unsigned(program_options *o) {
    const char *option = o->argv[o->at], *text = options_value(o);
    char *end = NULL;
    errno = 0;
    const unsigned long long value = strtoull(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || text[0] == '-')
        options_fail(o, "%s takes a whole number >= 0, not '%s'", option, text);
    return value;
}
