"""Emit the C source of the cffi extension ``mrseat._firmware`` (API mode).

Run by CMake at build time with the build environment's Python, so it imports
nothing but cffi. The function prototypes are read from the headers themselves
(a line ``@HEADER@`` in the declarations below: every prototype of
``firmware/HEADER``, :func:`prototypes`); what is written out here are the types,
the constants, the static inline functions and the prototypes cffi cannot read
as the header writes them (an array sized by a macro). It is the only place they
are repeated, and cffi checks them against the real headers when the extension
compiles.

Usage: python _ffi_build.py OUTPUT.c
"""
import re
import sys
from pathlib import Path

import cffi

FIRMWARE = Path(__file__).resolve().parents[2] / "firmware"
# a prototype: at the start of a line, not static (an inline definition) nor a typedef, up to its semicolon
_PROTOTYPE = re.compile(r"(?m)^(?!static|typedef|\s)([A-Za-z_][\w *]*?\bmrs_\w+\s*\([^;{}]*\)\s*);")

CDEF = r"""
typedef int32_t mrs_q31_t;
typedef int16_t mrs_q15_t;
#define MRS_Q31_FRAC_BITS ...
#define MRS_Q15_FRAC_BITS ...
#define MRS_FIXED_ABI_VERSION ...

int32_t mrs_sat_s32(int64_t x);
int16_t mrs_sat_s16(int32_t x);
int32_t mrs_add_sat_s32(int32_t a, int32_t b);
int32_t mrs_sub_sat_s32(int32_t a, int32_t b);
int32_t mrs_neg_sat_s32(int32_t a);
int64_t mrs_rshift_round_s64(int64_t x, uint32_t shift);
int32_t mrs_mul_shift_s32(int32_t a, int32_t b, uint32_t shift);
mrs_q31_t mrs_mul_q31(mrs_q31_t a, mrs_q31_t b);
mrs_q15_t mrs_mul_q15(mrs_q15_t a, mrs_q15_t b);
int32_t mrs_shl_sat_s32(int32_t a, uint32_t shift);
int32_t mrs_shr_round_s32(int32_t a, uint32_t shift);
int32_t mrs_clamp_s32(int32_t x, int32_t lo, int32_t hi);
@include/mrs/fixed.h@

typedef struct { int32_t m; uint32_t sh; } mrs_coef_t;
int32_t mrs_mul_coef(int32_t x, mrs_coef_t c);
int32_t mrs_mul2_coef(int32_t x1, mrs_coef_t c1, int32_t x2, mrs_coef_t c2);
int64_t mrs_add_sat_s64(int64_t a, int64_t b);
int64_t mrs_sub_sat_s64(int64_t a, int64_t b);
int64_t mrs_scale_s64(int64_t x, int32_t n);
int64_t mrs_half_round_s64(int64_t x);
int32_t mrs_hi_s64(int64_t x);

/* formats.h */
#define MRS_POS_FRAC_BITS ...
#define MRS_VEL_FRAC_BITS ...
#define MRS_ACC_FRAC_BITS ...
#define MRS_FORCE_FRAC_BITS ...
#define MRS_CUR_FRAC_BITS ...
#define MRS_STATE_FRAC_BITS ...
#define MRS_V0_FRAC_BITS ...

/* adrc.h */
typedef struct {
    mrs_coef_t l1; mrs_coef_t l2; mrs_coef_t l3; mrs_coef_t f_ep; mrs_coef_t f_xi2;
    mrs_coef_t f_xi3; mrs_coef_t force_to_u; uint32_t xi2_sh; uint32_t xi3_sh; int32_t f_max;
} mrs_adrc_coeffs_t;
typedef struct { int32_t xi1; int32_t xi2; int32_t xi3; bool started; } mrs_adrc_t;
@include/mrs/adrc.h@

/* absmotion.h */
typedef struct { mrs_coef_t e; mrs_coef_t g_a; mrs_coef_t g_v; } mrs_absmotion_coeffs_t;
typedef struct { int32_t v0; int32_t vs; int32_t zs; } mrs_absmotion_t;
@include/mrs/absmotion.h@

/* pid.h */
typedef struct {
    mrs_coef_t c_p; mrs_coef_t c_i; mrs_coef_t c_d; mrs_coef_t c_filt; mrs_coef_t c_aw; int32_t f_max;
} mrs_pid_coeffs_t;
typedef struct { int32_t f_i; int32_t dq; int32_t y_prev; int32_t f_cmd; int32_t y; bool started; } mrs_pid_t;
@include/mrs/pid.h@

/* expln.h */
@include/mrs/expln.h@

/* hysteresis.h */
typedef struct {
    mrs_coef_t k_with; mrs_coef_t k_against; int32_t rho; mrs_coef_t inv_rho; int32_t play;
} mrs_hyst_coeffs_t;
typedef struct { int32_t zeta; int32_t x_prev; bool started; } mrs_hyst_t;
@include/mrs/hysteresis.h@

/* damper.h */
typedef struct {
    mrs_coef_t c0_v[3]; mrs_coef_t alpha_z[3]; mrs_coef_t k0_x; int32_t k0_x0; int32_t i_max;
} mrs_damper_coeffs_t;
typedef struct { int32_t a; int32_t b; int32_t c; } mrs_damper_quad_t;
typedef struct { int32_t lo; int32_t hi; int32_t i_lo; int32_t i_hi; int32_t f_imax; } mrs_damper_range_t;
@include/mrs/damper.h@

/* comfort.h */
typedef struct {
    int32_t q_q; int32_t q_as; int32_t q_x; int32_t q_fm; uint32_t q_sh; int32_t f_x; int32_t f_v; int32_t f_q;
    int32_t f_as; int32_t f_fm; int32_t f_v0; int32_t f_a0; uint32_t f_sh; int32_t f_max;
} mrs_comfort_coeffs_t;
typedef struct { int32_t q; } mrs_comfort_t;
@include/mrs/comfort.h@

/* sky.h */
#define MRS_SKY_BANDS ...
typedef struct { int32_t f_x; int32_t f_v; int32_t f_v0; uint32_t f_sh; } mrs_sky_gains_t;
typedef struct {
    mrs_sky_gains_t band[4]; uint32_t n_edges; int32_t sev_a; int32_t sev_edge[3]; int32_t x_stop; int32_t na2_end;
    mrs_coef_t g_end; int32_t w0; int32_t w1; uint32_t w_default; int32_t f_max;
} mrs_sky_coeffs_t;
typedef struct { int32_t sev; int32_t scale; } mrs_sky_t;
@include/mrs/sky.h@

/* driver.h */
typedef struct { mrs_coef_t e; mrs_coef_t one_e; mrs_coef_t g; mrs_coef_t neg_ge; bool on; } mrs_driver_coeffs_t;
@include/mrs/driver.h@

/* supervisor.h */
#define MRS_FAULT_X_RANGE ...
#define MRS_FAULT_V_RANGE ...
#define MRS_FAULT_A_RANGE ...
#define MRS_FAULT_F_RANGE ...
#define MRS_FAULT_X_RATE ...
#define MRS_FAULT_STALE ...
#define MRS_FAULT_CMD_TIMEOUT ...
#define MRS_FAULT_MONITOR_STALE ...
#define MRS_FAULT_SENSOR_MASK ...
#define MRS_STATE_INIT ...
#define MRS_STATE_RUN ...
#define MRS_STATE_FAILSAFE ...
typedef struct {
    int32_t x_min; int32_t x_max; int32_t v_max; int32_t a_max; int32_t f_max; int32_t dx_max;
    uint16_t stale_limit; uint16_t cmd_timeout; uint16_t recover_count; uint16_t monitor_limit;
    int32_t i_max; int32_t i_failsafe; int32_t slew;
} mrs_supervisor_cfg_t;
typedef struct {
    uint16_t faults; uint16_t good; uint8_t state; bool have_prev; int32_t x_prev; int32_t i_out;
    uint16_t mon_flags; uint32_t mon_left;
} mrs_supervisor_t;

/* anfis.h, generated/mrs_anfis_model.h */
#define MRS_ANFIS_INPUTS ...
typedef struct {
    uint8_t n_rules; uint8_t n_mfs; uint8_t third_is_zeta; int32_t lo[5]; int32_t hi[5]; int32_t i_max;
    const uint8_t *mf_input; const int32_t *mf_center; const mrs_coef_t *mf_inv_sigma;
    const uint8_t *rule_mf; const int32_t *rule_bias; const mrs_coef_t *rule_coef;
} mrs_anfis_model_t;
int32_t mrs_anfis_eval(const mrs_anfis_model_t *m, const int32_t in[5]);
const mrs_anfis_model_t *mrs_anfis_model_default_get(void);
#define MRS_ANFIS_MODEL_FORMAT ...

/* lookup.h, generated/mrs_anfis_lookup.h */
typedef struct {
    uint16_t n_u; uint16_t n_rho; int32_t u_lo; int32_t u_hi; int32_t rho_lo; int32_t rho_hi; int32_t u_scale;
    int32_t rho_scale; const uint16_t *s;
} mrs_lookup_t;
@include/mrs/lookup.h@
const mrs_lookup_t *mrs_anfis_lookup_default_get(void);
#define MRS_ANFIS_LOOKUP_FORMAT ...

/* e2e.h */
typedef enum { MRS_E2E_OK = 0, MRS_E2E_OK_SOME_LOST = 1, MRS_E2E_REPEATED = 2, MRS_E2E_WRONG_SEQUENCE = 3,
               MRS_E2E_WRONG_CRC = 4, MRS_E2E_NO_NEW_DATA = 5, MRS_E2E_INITIAL = 6, MRS_E2E_SYNC = 7 } mrs_e2e_status_t;
typedef struct { uint8_t max_delta_init; uint8_t sync_frames; } mrs_e2e_rx_cfg_t;
typedef struct { uint8_t max_delta; uint8_t next; uint16_t lost; ...; } mrs_e2e_rx_t;
typedef enum { MRS_E2E_SM_NODATA = 0, MRS_E2E_SM_INIT = 1, MRS_E2E_SM_VALID = 2, MRS_E2E_SM_INVALID = 3 }
    mrs_e2e_sm_state_t;
typedef struct {
    uint8_t window; uint8_t min_ok_init; uint8_t max_err_init; uint8_t min_ok_valid; uint8_t max_err_valid;
    uint8_t min_ok_invalid; uint8_t max_err_invalid;
} mrs_e2e_sm_cfg_t;
typedef struct { mrs_e2e_sm_state_t state; ...; } mrs_e2e_sm_t;
#define MRS_E2E_SM_CLASS_NONE ...
#define MRS_E2E_SM_CLASS_OK ...
#define MRS_E2E_SM_CLASS_ERROR ...
#define MRS_E2E_SM_CLASS_OTHER ...
@include/mrs/e2e.h@

/* can_frame.h */
#define MRS_CAN_EFF_FLAG ...
#define MRS_CAN_RTR_FLAG ...
typedef struct { uint32_t id; uint8_t dlc; uint8_t data[8]; } mrs_can_frame_t;

/* controller.h types first (canio.h uses them) */
typedef struct {
    int32_t x_rel; int32_t v_rel; int32_t a_floor; int32_t a_seat; uint16_t sample_age; uint16_t cmd_age; bool enable;
} mrs_sensors_t;
typedef struct { int32_t force; uint8_t weight; } mrs_monitor_t;
typedef struct { int32_t current; int32_t f_demand; int32_t f_desired; uint16_t faults; uint8_t state; } mrs_output_t;

/* generated/mrs_frames.h */
typedef struct {
    uint32_t e2e_crc; uint32_t e2e_counter; int32_t x_rel; int32_t v_rel; int32_t a_floor; int32_t a_seat;
} mrs_frame_sensor_t;
typedef struct { uint32_t e2e_crc; uint32_t e2e_counter; int32_t force; uint32_t i_meas;
                 uint32_t w_setting; } mrs_frame_force_t;
typedef struct { uint32_t e2e_crc; uint32_t e2e_counter; uint32_t mode; uint32_t i_cmd; } mrs_frame_current_t;
typedef struct {
    uint32_t e2e_crc; uint32_t e2e_counter; uint32_t state; uint32_t faults; uint32_t e2e_sensor; uint32_t e2e_force;
    uint32_t lost_frames; uint32_t sm_sensor; uint32_t sm_force; uint32_t rx_errors;
} mrs_frame_status_t;
void mrs_frame_sensor_pack(uint8_t dst[8], const mrs_frame_sensor_t *src);
void mrs_frame_sensor_unpack(mrs_frame_sensor_t *dst, const uint8_t src[8]);
void mrs_frame_force_pack(uint8_t dst[8], const mrs_frame_force_t *src);
void mrs_frame_force_unpack(mrs_frame_force_t *dst, const uint8_t src[8]);
void mrs_frame_current_pack(uint8_t dst[8], const mrs_frame_current_t *src);
void mrs_frame_current_unpack(mrs_frame_current_t *dst, const uint8_t src[8]);
void mrs_frame_status_pack(uint8_t dst[8], const mrs_frame_status_t *src);
void mrs_frame_status_unpack(mrs_frame_status_t *dst, const uint8_t src[8]);

/* canio.h */
#define MRS_RX_WRONG_DLC ...
#define MRS_RX_EXTENDED ...
#define MRS_RX_REMOTE ...
#define MRS_RX_UNKNOWN_ID ...
typedef uint8_t mrs_rx_status_t;
typedef struct { mrs_e2e_rx_cfg_t rx; mrs_e2e_sm_cfg_t sm; } mrs_canio_cfg_t;
typedef struct {
    mrs_e2e_rx_t rx_sensor; mrs_e2e_rx_t rx_force; mrs_e2e_sm_t sm_sensor; mrs_e2e_sm_t sm_force;
    mrs_monitor_t monitor; bool fresh_force; uint16_t form_errors; mrs_rx_status_t st_sensor; mrs_rx_status_t st_force;
    ...;
} mrs_canio_t;
bool mrs_canio_cfg_ok(const mrs_canio_cfg_t *cfg);

/* controller.h */
typedef enum { MRS_OK = 0, MRS_ERR_NULL = 1, MRS_ERR_CONFIG = 2 } mrs_status_t;
#define MRS_LAW_PASSIVE ...
#define MRS_LAW_ADRC ...
#define MRS_LAW_PID ...
#define MRS_LAW_COMFORT ...
#define MRS_LAW_SKY ...
#define MRS_INVERSE_ANALYTIC ...
#define MRS_INVERSE_ANFIS ...
#define MRS_INVERSE_LOOKUP ...
typedef struct {
    uint8_t law; uint8_t inverse; uint8_t idle; int32_t passive_current;
    mrs_adrc_coeffs_t adrc; mrs_pid_coeffs_t pid; mrs_comfort_coeffs_t comfort; mrs_sky_coeffs_t sky;
    mrs_driver_coeffs_t driver;
    mrs_absmotion_coeffs_t est; mrs_hyst_coeffs_t hyst; mrs_damper_coeffs_t damper; mrs_supervisor_cfg_t sup;
    const mrs_anfis_model_t *anfis; const mrs_lookup_t *lookup;
} mrs_controller_cfg_t;
typedef struct {
    const mrs_controller_cfg_t *cfg; mrs_adrc_t adrc; mrs_pid_t pid; mrs_comfort_t comfort; mrs_sky_t sky;
    mrs_absmotion_t est;
    mrs_hyst_t hyst; mrs_supervisor_t sup; int32_t f_desired; int32_t i_model; bool pending; int32_t v_prev;
    int32_t f_prev; bool have_prev;
} mrs_controller_t;
@include/mrs/controller.h@

/* ecu.h */
#define MRS_ECU_MODE_FAILSAFE ...
#define MRS_ECU_MODE_RUN ...
typedef struct { const mrs_controller_cfg_t *ctrl; mrs_canio_cfg_t can; uint16_t status_every; } mrs_ecu_cfg_t;
typedef struct { mrs_canio_t io; mrs_output_t out; uint32_t period; ...; } mrs_ecu_t;
typedef struct { uint8_t current[8]; bool status_due; } mrs_ecu_tx_t;
@include/mrs/ecu.h@
extern const mrs_controller_cfg_t mrs_config_default;
extern const mrs_ecu_cfg_t mrs_ecu_config_default;

/* port/host/batch.h */
enum { MRS_FLAT_X_REL, MRS_FLAT_V_REL, MRS_FLAT_A_SEAT, MRS_FLAT_A_FLOOR, MRS_FLAT_FORCE, MRS_FLAT_IN };
enum { MRS_FLAT_CURRENT, MRS_FLAT_F_DEMAND, MRS_FLAT_F_DESIRED, MRS_FLAT_FAULTS, MRS_FLAT_STATE, MRS_FLAT_OUT };
@port/host/batch.h@

/* port/host/twin.h */
typedef struct { double offset; double scale; int32_t lo; int32_t hi; } mrs_twin_signal_t;
enum { MRS_TWIN_X_REL, MRS_TWIN_V_REL, MRS_TWIN_A_SEAT, MRS_TWIN_A_FLOOR, MRS_TWIN_FORCE, MRS_TWIN_I_MEAS,
       MRS_TWIN_W_SETTING, MRS_TWIN_I_CMD, MRS_TWIN_SIGNALS };
enum { MRS_TWIN_CURRENT, MRS_TWIN_F_DEMAND, MRS_TWIN_F_DESIRED, MRS_TWIN_FAULTS, MRS_TWIN_STATE, MRS_TWIN_CLIPPED,
       MRS_TWIN_OUT };
typedef struct {
    mrs_ecu_t *ecu; mrs_e2e_rx_t *drv_rx; const mrs_e2e_rx_cfg_t *drv_rx_cfg; mrs_e2e_sm_t *drv_sm;
    const mrs_e2e_sm_cfg_t *drv_sm_cfg; mrs_twin_signal_t sig[8]; double safe_current; double last_valid;
    uint32_t timeout; uint32_t missing; uint32_t mon_every; uint32_t k; uint32_t clipped[4]; uint32_t outcomes[8];
    uint8_t ctr_sensor; uint8_t ctr_force; bool mon_pending; bool applied_safe; uint8_t mon[8]; ...;
} mrs_twin_t;
@port/host/twin.h@
"""

SOURCE = r"""
#include "mrs/fixed.h"
#include "mrs/formats.h"
#include "mrs/adrc.h"
#include "mrs/absmotion.h"
#include "mrs/pid.h"
#include "mrs/expln.h"
#include "mrs/hysteresis.h"
#include "mrs/damper.h"
#include "mrs/comfort.h"
#include "mrs/sky.h"
#include "mrs/driver.h"
#include "mrs/supervisor.h"
#include "mrs/controller.h"
#include "mrs/anfis.h"
#include "mrs/e2e.h"
#include "mrs/canio.h"
#include "mrs/ecu.h"
#include "mrs_frames.h"
#include "mrs_config_default.h"
#include "mrs_anfis_model.h"
#include "mrs_anfis_lookup.h"
#include "batch.h"
#include "twin.h"

static const mrs_anfis_model_t *mrs_anfis_model_default_get(void) { return &mrs_anfis_model_default; }
static const mrs_lookup_t *mrs_anfis_lookup_default_get(void) { return &mrs_anfis_lookup_default; }
"""


def prototypes(header: str) -> str:
    """Every function prototype of ``firmware/<header>`` (``include/mrs/e2e.h``), one a line as cffi reads them:
    comments, preprocessor lines and static inline definitions left out, attribute macros (``MRS_MUST_CHECK``)
    taken off."""
    text = re.sub(r"/\*.*?\*/", " ", (FIRMWARE / header).read_text(), flags=re.S)
    text = "\n".join(ln for ln in re.sub(r"//[^\n]*", " ", text).splitlines() if not ln.lstrip().startswith("#"))
    decls = [re.sub(r"^(?:MRS_[A-Z0-9_]+\s+)+", "", m.group(1)) for m in _PROTOTYPE.finditer(text)]
    if not decls:
        sys.exit(f"_ffi_build.py: no prototype in firmware/{header}")
    return "\n".join(" ".join(d.split()) + ";" for d in decls)


def cdef() -> str:
    """The declarations cffi is given: :data:`CDEF` with each ``@HEADER@`` line replaced by the header's
    prototypes."""
    return re.sub(r"(?m)^@([\w/.]+)@$", lambda m: prototypes(m.group(1)), CDEF)


def build_ffi() -> cffi.FFI:
    ffi = cffi.FFI()
    ffi.cdef(cdef())
    ffi.set_source("mrseat._firmware", SOURCE)
    return ffi


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: _ffi_build.py OUTPUT.c")
    build_ffi().emit_c_code(sys.argv[1])
