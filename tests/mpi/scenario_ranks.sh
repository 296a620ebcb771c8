#!/usr/bin/env bash
# MPI scenario test (issue 13): `rubble run SCENARIO` under mpirun on R ranks writes the same
# results as one process with exact sums, to the last bit, and a run saved on one rank count
# restarts on another with the same results.
#
# Usage: scenario_ranks.sh RUBBLE MPIEXEC "MPIEXEC_FLAGS" SCENARIO END HALF "R R ..." SAVE:RESUME [--set k=v ...]
#   R      a rank count (one thread each), or RxT: R ranks of T OpenMP threads
#   END    the end time of every run [s]; HALF: where the restarted run was saved (a multiple
#          of output.every, so that the saved run's last row is one of the full run's rows)
#   SAVE:RESUME  rank counts of the saved and of the continued run (0: one process, no mpirun)
#
# Compared, byte for byte: timeseries.csv (every column but list_builds: a distributed run
# builds its lists where one process updates them, which changes no result), product.csv,
# psd.csv, breakage.csv, final.xyz (by id), and summary.json's results (mass balance, sizes,
# breakage counts and energies, energies, parts, measurements). The mass balance must close to
# 1e-12 of the mass fed.
set -euo pipefail
rubble=$1 mpiexec=$2 flags=$3 scenario=$4 end=$5 half=$6 ranks=$7 restart=$8
shift 8
sets=(--set "time.end=$end" --set output.vtk=false --set output.plots=false --set output.final_particles=true
      --set contact.exact_sums=true "$@")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
run() { # run OUT RANKS [extra args]: RANKS 0 is one process without mpirun; RxT: R ranks of T threads
  local out=$1 n=$2 t=1
  shift 2
  if [[ $n == *x* ]]; then t=${n#*x} n=${n%x*}; fi
  if [ "$n" = 0 ]; then
    "$rubble" run "$scenario" "${sets[@]}" --threads "$t" --quiet --out "$work/$out" "$@"
  else
    # shellcheck disable=SC2086
    "$mpiexec" -n "$n" $flags "$rubble" run "$scenario" "${sets[@]}" --threads "$t" --fixed-threads --quiet \
      --out "$work/$out" "$@"
  fi
}
compare() { # compare A B: A is the reference
  "$py" - "$work/$1" "$work/$2" <<'PY'
import csv, json, os, sys
a, b = sys.argv[1], sys.argv[2]
bad = []
def rows(path, drop=()):
    with open(path) as f:
        r = list(csv.reader(f))
    keep = [k for k, h in enumerate(r[0]) if h not in drop]
    return [[row[k] for k in keep] for row in r]
for name in ("timeseries.csv", "product.csv", "psd.csv", "breakage.csv"):
    pa, pb = os.path.join(a, name), os.path.join(b, name)
    if not os.path.exists(pa) and not os.path.exists(pb):
        continue
    ra, rb = rows(pa, ("list_builds",)), rows(pb, ("list_builds",))
    if ra != rb:
        first = next((k for k in range(min(len(ra), len(rb))) if ra[k] != rb[k]), min(len(ra), len(rb)))
        bad.append(f"{name}: {len(ra)} and {len(rb)} rows, first difference in row {first}: "
                   f"{ra[first] if first < len(ra) else None} | {rb[first] if first < len(rb) else None}")
def final(path):
    with open(path) as f:
        return sorted((l for l in f if not l.startswith("#")), key=lambda l: int(l.split()[0]))
if final(os.path.join(a, "final.xyz")) != final(os.path.join(b, "final.xyz")):
    bad.append("final.xyz differs")
sa, sb = (json.load(open(os.path.join(p, "summary.json"))) for p in (a, b))
for key in ("particles", "mass_balance_kg", "feed", "product", "in_system", "fragmentation_degree",
            "stabilisation_time_s", "energy_J", "parts", "measurements", "ended_by", "time_s", "steps"):
    if sa.get(key) != sb.get(key):
        bad.append(f"summary.json {key}: {sa.get(key)} != {sb.get(key)}")
if "breakage" in sa:
    for key in ("breakage_events", "damage_events", "progeny", "fines_mass_kg", "breakage_energy_J", "by_generation"):
        if sa["breakage"].get(key) != sb.get("breakage", {}).get(key):
            bad.append(f"summary.json breakage.{key}: {sa['breakage'].get(key)} != {sb.get('breakage', {}).get(key)}")
mb = sb["mass_balance_kg"]
scale = mb["initial"] + mb["fed"]
if not abs(mb["error"]) <= 1e-12 * max(scale, 1e-30):
    bad.append(f"mass balance error {mb['error']} kg of {scale} kg")
if bad:
    print(f"{os.path.basename(b)} differs from {os.path.basename(a)}:\n  " + "\n  ".join(bad))
    sys.exit(1)
print(f"{os.path.basename(b)}: same as {os.path.basename(a)} ({sb['particles']} particles, "
      f"{sum(1 for _ in open(os.path.join(b, 'product.csv'))) - 1} product rows, mass error {mb['error']:.3g} kg)")
PY
}
run ref 0
"$py" - "$work/ref" <<'PY'
import json, sys
s = json.load(open(sys.argv[1] + "/summary.json"))
# the test means something only when the run did what it is there for
assert s["particles"] > 0, "no particles at the end"
assert s["ranks"] == 1
if "breakage" in s:
    assert s["breakage"]["breakage_events"] > 0, "nothing broke"
PY
# the comparison sees the order of sums: double sums (one process) give other bits
sets+=(--set contact.exact_sums=false)
run double 0
sets=("${sets[@]:0:${#sets[@]}-2}")
if compare ref double >/dev/null; then
  echo "double sums gave the same bits as exact sums: the comparison cannot see a rank-dependent order"
  exit 1
fi
echo "double: differs from ref (as it must)"
status=0
for n in $ranks; do
  run "r$n" "$n"
  compare ref "r$n" || status=1
  "$py" -c "import json,sys; s=json.load(open('$work/r$n/summary.json')); sys.exit(0 if s['ranks']==${n%x*} else 1)" ||
    { echo "r$n: summary.json ranks is not ${n%x*}"; status=1; }
done
save=${restart%%:*} resume=${restart##*:}
sets_half=("${sets[@]}" --set "time.end=$half")
saved=("${sets[@]}")
sets=("${sets_half[@]}")
run "saved$save" "$save"
sets=("${saved[@]}")
run "resumed$save-$resume" "$resume" --restart "$work/saved$save/checkpoint.rbk"
compare ref "resumed$save-$resume" || status=1
exit $status
