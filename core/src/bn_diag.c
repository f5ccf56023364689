/* bn_diag.c: names, severities and descriptions from BN_DIAG_LIST. */
#include "bn/bn_diag.h"

#include <string.h>

typedef struct diag_row {
    const char *code;
    bn_severity sev;
    const char *desc;
} diag_row;

static const diag_row rows[BN_DIAG_COUNT] = {
    [BN_DIAG_NONE] = {"NONE", BN_SEV_HINT, ""},
#define BN__DIAG_ROW(num, code, sev, desc) [num] = {#code, sev, desc},
    BN_DIAG_LIST(BN__DIAG_ROW)
#undef BN__DIAG_ROW
};

const char *bn_diag_code(bn_diag_id id) { return (id > 0 && id < BN_DIAG_COUNT) ? rows[id].code : "NONE"; }
bn_severity bn_diag_severity(bn_diag_id id) { return (id > 0 && id < BN_DIAG_COUNT) ? rows[id].sev : BN_SEV_HINT; }
const char *bn_diag_description(bn_diag_id id) { return (id > 0 && id < BN_DIAG_COUNT) ? rows[id].desc : ""; }

bn_diag_id bn_diag_from_code(const char *code)
{
    for (int i = 1; i < BN_DIAG_COUNT; i++)
        if (rows[i].code && strcmp(rows[i].code, code) == 0)
            return (bn_diag_id)i;
    return BN_DIAG_NONE;
}

const char *bn_severity_name(bn_severity s)
{
    switch (s) {
    case BN_SEV_ERROR: return "error";
    case BN_SEV_WARNING: return "warning";
    case BN_SEV_INFO: return "info";
    default: return "hint";
    }
}
