/* Prints the table of every scene parameter as Markdown, from the public API alone
 * (lpm_scene_parameter_count, lpm_scene_parameter_info): the generated block of
 * docs/parameters.md, which ctest parameters_doc keeps equal to this program's output. */
#include "lpm/lpm.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The text with each '|' escaped, so that it stays in its table cell. */
static void cell(const char *text) {
    for (; *text; ++text) {
        if (*text == '|') putchar('\\');
        putchar(*text);
    }
}

/* A number's canonical text (17 digits) in the shortest form that reads back the same, without
 * an exponent between 1e-4 and 1e16 (1000, not 1e+03). */
static void number(const char *text) {
    double value = strtod(text, NULL), size = fabs(value);
    char shortest[32];
    for (int digits = 1; digits <= 17; ++digits) {
        snprintf(shortest, sizeof shortest, "%.*g", digits, value);
        int exponent = strchr(shortest, 'e') != NULL;
        if (strtod(shortest, NULL) == value && !(exponent && size >= 1e-4 && size < 1e16)) break;
    }
    fputs(shortest, stdout);
}

int main(void) {
    size_t count = lpm_scene_parameter_count();
    if (count == 0) {
        fprintf(stderr, "list_parameters: no parameters\n");
        return 1;
    }
    puts("| name | kind | default | allowed | meaning |");
    puts("| --- | --- | --- | --- | --- |");
    for (size_t i = 0; i < count; ++i) {
        const char *name, *kind, *default_value, *allowed, *description;
        if (lpm_scene_parameter_info(i, &name, &kind, &default_value, &allowed, &description) != LPM_OK) {
            fprintf(stderr, "list_parameters: %s\n", lpm_last_error());
            return 1;
        }
        int is_choice = strcmp(kind, "choice") == 0;
        printf("| `%s` | %s | ", name, kind);
        if (default_value[0] == '\0')
            fputs("\xe2\x80\x94", stdout); /* an em dash: no default */
        else if (is_choice)
            printf("`%s`", default_value);
        else
            number(default_value);
        fputs(" | ", stdout);
        if (is_choice) { /* `a`, `b`, `c` */
            fputs("`", stdout);
            for (const char *c = allowed; *c; ++c) {
                if (*c == '|')
                    fputs("`, `", stdout);
                else
                    putchar(*c);
            }
            fputs("`", stdout);
        } else {
            cell(allowed);
        }
        fputs(" | ", stdout);
        cell(description);
        puts(" |");
    }
    return 0;
}
