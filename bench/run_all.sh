#!/usr/bin/env bash
# Every set in ../shared/data through `reodesic bench`, then the ablation (the paper's Table 2) on scape,
# scape with 3 tunnels and topkids. Per-pair CSVs, error-fraction curves (CSV + SVG) and the printed
# tables go to OUT (default build/results). Takes two hours or more on 2 cores, mostly the ablations.
#   bench/run_all.sh [OUT] [sets...]
# With sets named, only those run; "tunnels" names SCAPE with 3 tunnels and "ablation" the three
# ablations (both run when no set is named).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out=${1:-build/results}
shift || true
data=../shared/data
sets=("$@")
[ ${#sets[@]} -gt 0 ] || sets=(scape tosca faust topkids shrec19 shortcut faust-remeshed tosca-remeshed kids topkids-highres lion-cat tunnels ablation)
mkdir -p "$out"
# Left-right symmetries of the sets whose targets share vertex ids (derived from the data, kept in OUT):
# they add the flipped pairs (the paper's "% flips") and the mean with flips accepted.
build/reodesic symmetry "$data"/scape/meshes/*.off -o "$out/scape.sym" | tail -n 1
build/reodesic symmetry "$data"/faust/meshes/*.ply -o "$out/faust.sym" | tail -n 1
build/reodesic symmetry "$data/topkids/meshes/kid00.off" -o "$out/topkids.sym"
# SHREC'19's targets have their own connectivity: each one's own symmetry.
symmetry_of() { [ -f "$out/$1.sym" ] && echo "--symmetry $out/$1.sym" || { [ "$1" = shrec19 ] && echo "--symmetry each"; } || true; }
for s in "${sets[@]}"; do
  [ "$s" = ablation ] || [ "$s" = tunnels ] && continue
  echo "== $s"
  # shellcheck disable=SC2046
  build/reodesic bench "$data/$s" --out "$out/$s.csv" --curves "$out/$s-curve" $(symmetry_of "$s") | tee "$out/$s.txt"
done
# TOSCA as the paper's Table 1 runs it: M = 7 for the classes it calls TOSCA7 (the animals), 5 for the
# humans (TOSCA5).
case " ${sets[*]} " in *" tosca "*)
  echo "== tosca, the paper's protocol (M = 7 for the animals)"
  build/reodesic bench "$data/tosca" --pair-options 'cat|centaur|dog|horse|wolf=-M 7' --out "$out/tosca-paper.csv" --curves "$out/tosca-paper-curve" | tee "$out/tosca-paper.txt"
esac
# Site rules loosened so that every SCAPE source gets three tunnels (the defaults give 6 of 12).
# Three draws: one says little (11.1, 16.3, 23.6 at session 23's default; NOTES.md section 55).
scapet="tunnels=3,seed=1,gap=40,ratio=2.5"
case " ${sets[*]} " in *" tunnels "*)
  for seed in 1 2 3; do
    spec="tunnels=3,seed=$seed,gap=40,ratio=2.5"
    name=scape-tunnels; [ "$seed" = 1 ] || name="scape-tunnels-seed$seed"
    echo "== scape with tunnels ($spec)"
    build/reodesic bench "$data/scape" --perturb "$spec" --symmetry "$out/scape.sym" --out "$out/$name.csv" --curves "$out/$name-curve" | tee "$out/$name.txt"
  done
esac
case " ${sets[*]} " in *" ablation "*) ;; *) exit 0 ;; esac
for s in scape topkids; do
  echo "== ablation $s"
  build/reodesic bench "$data/$s" --ablation --symmetry "$out/$s.sym" --out "$out/ablation-$s.csv" --curves "$out/ablation-$s-curve" | tee "$out/ablation-$s.txt"
done
echo "== ablation scape with tunnels"
build/reodesic bench "$data/scape" --perturb "$scapet" --ablation --symmetry "$out/scape.sym" --out "$out/ablation-scape-tunnels.csv" --curves "$out/ablation-scape-tunnels-curve" | tee "$out/ablation-scape-tunnels.txt"
