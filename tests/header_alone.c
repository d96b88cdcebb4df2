/* The public header alone, included twice (its guard), with nothing before it. */
#include "lpm/lpm.h"
#include "lpm/lpm.h"

int main(void) {
    lpm_status status = LPM_OK;
    return (int)status + (LPM_VERSION_GE(0, 0, 0) ? 0 : 1);
}
