/* Command-line options of the example and study programs (examples/, bench/), parsed the same way
 * in all of them: --help (or -h) prints the program's usage on stdout and exits 0; an unknown
 * option, or an option whose value is missing or malformed, prints what is wrong and the usage on
 * stderr and exits 2. Nothing is written before the options are read.
 *
 *     program_options o = options_start(argc, argv, "name", usage);
 *     for (const char *arg; (arg = options_next(&o));) {
 *         if (!strcmp(arg, "--steps")) steps = (int)options_long(&o, 1, 1000000);
 *         else if (!strcmp(arg, "--out")) dir = options_value(&o);
 *         else options_unknown(&o);
 *     } */
#ifndef LPM_PROGRAM_OPTIONS_H
#define LPM_PROGRAM_OPTIONS_H

#include <stdio.h>

#if defined(__GNUC__)
#define OPTIONS_PRINTF(f, a) __attribute__((format(printf, f, a)))
#define OPTIONS_NORETURN __attribute__((noreturn))
#else
#define OPTIONS_PRINTF(f, a)
#define OPTIONS_NORETURN
#endif

typedef struct program_options {
    int argc;
    char **argv;
    int at;            /* the argument options_next returned last */
    const char *name;  /* the program's name, for messages */
    const char *usage; /* "usage: NAME ...\n" and what the program does */
} program_options;

program_options options_start(int argc, char **argv, const char *name, const char *usage);

/* The next argument, or NULL after the last. --help and -h print the usage and exit 0;
 * --list-parameters prints every scene parameter (options_list_parameters) and exits 0. */
const char *options_next(program_options *o);

/* The value after the current option; a missing one is a usage error. */
const char *options_value(program_options *o);

/* The value after the current option as a whole decimal number in [min, max]. */
long options_long(program_options *o, long min, long max);
unsigned long long options_unsigned(program_options *o);

/* Whether the current argument looks like an option (starts with '-' and is not "-"). */
int options_is_option(const program_options *o);

/* Every scene parameter the library knows, one a line: name, kind, default, allowed values or
 * range, meaning (from lpm_scene_parameter_info; the same table as docs/parameters.md). */
void options_list_parameters(FILE *out);

/* A usage error: "NAME: message", then the usage, on stderr; exit 2. */
OPTIONS_NORETURN OPTIONS_PRINTF(2, 3) void options_fail(const program_options *o, const char *format, ...);

/* The current argument is not one the program knows: a usage error. */
OPTIONS_NORETURN void options_unknown(const program_options *o);

#endif
