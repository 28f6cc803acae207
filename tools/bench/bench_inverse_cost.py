"""Benchmark: instructions per evaluation of the two firmware inverses, counted by valgrind.

    python tools/bench/bench_inverse_cost.py

Builds a small driver (gcc -O2, the firmware sources) that evaluates the
compiled ANFIS model and the analytic inverse on the same 10 000 checking
samples, runs it under ``valgrind --tool=callgrind`` (instruction counts do
not depend on machine load), and prints instructions per call on this host
(x86-64) side by side. Cortex-M4 counts come with the emulated target (issue 6).
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include "mrs/anfis.h"
#include "mrs/damper.h"
#include "mrs_anfis_model.h"
extern const mrs_damper_coeffs_t DAMPER;
int main(int argc, char **argv) {
    FILE *f = fopen(argv[1], "r"); char line[256]; int n = 0; static int32_t in[20000][6];
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == 'x') continue;
        long long v[6];
        if (sscanf(line, "%lld,%lld,%lld,%lld,%lld,%lld", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) == 6 && n < 20000) {
            for (int j = 0; j < 6; j++) in[n][j] = (int32_t)v[j];
            n++;
        }
    }
    fclose(f);
    volatile int32_t sink = 0;
    if (argv[2][0] == 'a') {
        for (int k = 0; k < n; k++) sink += mrs_anfis_eval(&mrs_anfis_model_default, in[k]);
    } else if (argv[2][0] == 'i') {
        for (int k = 0; k < n; k++) {
            mrs_damper_quad_t q = mrs_damper_motion(&DAMPER, in[k][0], in[k][1], 1 << 29);
            sink += mrs_damper_inverse(&DAMPER, &q, in[k][3]);
        }
    }
    printf("%d %d\n", n, (int)sink);
    return 0;
}
"""


def main() -> int:
    if shutil.which("valgrind") is None or shutil.which("gcc") is None:
        print("error: needs gcc and valgrind (apt-get install valgrind)", file=sys.stderr)
        return 2
    from mrseat.fw import coefficients
    from mrseat.models.bouc_wen import BoucWenParams

    c = coefficients.damper_coeffs(BoucWenParams.preset())
    co = lambda k: f"{{{k.m}, {k.sh}u}}"  # noqa: E731
    damper_c = ('#include "mrs/damper.h"\nconst mrs_damper_coeffs_t DAMPER = {{' + ", ".join(co(k) for k in c["c0_v"])
                + "}, {" + ", ".join(co(k) for k in c["alpha_z"]) + f"}}, {co(c['k0_x'])}, {c['k0_x0']}, {c['i_max']}}};\n")
    vec = REPO / "tests" / "vectors" / "anfis_default.csv"
    with tempfile.TemporaryDirectory() as td:
        td = Path(td)
        (td / "driver.c").write_text(DRIVER)
        (td / "damper_cfg.c").write_text(damper_c)
        srcs = [str(td / "driver.c"), str(td / "damper_cfg.c")] + [str(p) for p in (REPO / "firmware" / "src").glob("*.c")
                                                                   if p.name in ("anfis.c", "expln.c", "damper.c", "fixed.c")]
        srcs += [str(REPO / "firmware" / "generated" / n) for n in ("mrs_tables.c", "mrs_anfis_model.c")]
        exe = td / "drv"
        subprocess.run(["gcc", "-O2", "-std=c99", f"-I{REPO}/firmware/include", f"-I{REPO}/firmware/generated", *srcs,
                        "-o", str(exe)], check=True)
        counts = {}
        for mode in ("none", "anfis", "inverse"):
            out = td / f"cg.{mode}"
            r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(exe), str(vec), mode],
                               capture_output=True, text=True, check=True)
            n = int(r.stdout.split()[0])
            m = re.search(r"Collected : (\d+)", r.stderr)
            counts[mode] = int(m.group(1))
    per = {k: (counts[k] - counts["none"]) / n for k in ("anfis", "inverse")}
    print(f"instructions per evaluation on this host (x86-64, gcc -O2), {n} checking samples, valgrind callgrind:")
    print(f"  compiled ANFIS (32 rules, 10 MFs)      {per['anfis']:8.0f}")
    print(f"  analytic inverse (F(I) + quadratic root) {per['inverse']:8.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
