#!/usr/bin/env bash
# Builds a held-out set: the shapes of the same benchmarks that ../shared/data does not hold,
# with their ground truth, laid out as ../shared/data is so that `symflow eval` finds it.
#
# ../shared/data's SHREC'07, TOSCA high-res and SCAPE files are byte-identical copies of files
# in the public repository Batucan2601/Intrinsic-Symmetry-Curve-Generation- (see its README and
# PROVENANCE.tsv). That repository holds more of each benchmark: SHREC'07 watertight objects of
# 19 classes with landmarks, further TOSCA poses (and the david, gorilla and horse classes), and
# further SCAPE poses. This script copies those out of a clone, leaving out every file that
# ../shared/data already has, so that a default chosen on the shared data can be checked on
# shapes it was not chosen on (docs/sensitivity.md § Held-out shapes).
#
# The licences forbid redistribution: the output goes to a folder outside this repository and
# must stay there.
#
# usage: experiments/heldout.sh CLONE OUT [SHARED]
#   CLONE   a git clone of github.com/Batucan2601/Intrinsic-Symmetry-Curve-Generation-
#           (commit 85cdce6, as in PROVENANCE.tsv; a bare clone works too)
#   OUT     the folder to write: OUT/{shrec07,tosca,scape}/{meshes,corrs}
#   SHARED  ../shared/data by default
# then, per set:
#   symflow --threads 2 run default OUT/<set>/meshes --out runs/heldout-<set> --keep-going
#   symflow eval runs/heldout-<set>
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,23p' "$0"; exit 2; }
clone=$1 out=$2 shared=${3:-$(dirname "$0")/../../shared/data}
data=Trilateral/Mesh/SCB/Data
git -C "$clone" rev-parse --verify -q HEAD > /dev/null || { echo "not a git clone: $clone" >&2; exit 1; }

# extract SRC SET SHARED_SET REGEX: the meshes of $data/SRC/Meshes matching REGEX that
# SHARED/SHARED_SET/meshes does not hold, and every ground-truth file of $data/SRC/Corrs.
extract() {
  local src=$1 set=$2 shared_set=$3 pattern=$4 f
  mkdir -p "$out/$set/meshes" "$out/$set/corrs"
  git -C "$clone" ls-tree -r --name-only HEAD "$data/$src/Meshes" | grep -E "$pattern" |
    while read -r f; do
      [ -e "$shared/$shared_set/meshes/$(basename "$f")" ] && continue
      git -C "$clone" show "HEAD:$f" > "$out/$set/meshes/$(basename "$f")"
    done
  git -C "$clone" ls-tree -r --name-only HEAD "$data/$src/Corrs" |
    while read -r f; do
      git -C "$clone" show "HEAD:$f" > "$out/$set/corrs/$(basename "$f")"
    done
}
extract watertight_shrec07 shrec07 shrec07_watertight '/[0-9]+\.off$'
extract TOSCA tosca tosca_hires '/[a-z]+[0-9]+\.off$'
extract SCAPE scape scape '/mesh[0-9]+\.off$'

# A SHREC'07 object is scored only with its landmarks (<id>.vts) and its class's orbits
# (<class>.sym.info, class (id - 1) / 20 + 1); class 19 (vase) has none.
for m in "$out"/shrec07/meshes/*.off; do
  id=$(basename "$m" .off) class=$(( ( $(basename "$m" .off) - 1 ) / 20 + 1 ))
  [ -e "$out/shrec07/corrs/$id.vts" ] && [ -e "$out/shrec07/corrs/$class.sym.info" ] || rm "$m"
done
# TOSCA's and SCAPE's landmarks are one file per class (cat.pid, SCAPE's 1.pid), numbered on the
# class's template: a pose remeshed apart from it (cat11, cat12, centaur6, SCAPE mesh051, 071,
# 073: other vertex counts, NOFF headers) has no ground truth. Keep the poses with the
# template's vertex count, the most common one of the class in the clone and SHARED together.
verts() { awk 'NF && $1 !~ /^#/ && !/OFF/ { print $1; exit }' "$1"; }
for set in tosca scape; do
  shared_set=$set; [ "$set" = tosca ] && shared_set=tosca_hires
  # "<vertices> <class> <file>" per mesh, read once; the template is the class's commonest count.
  counts=$(for t in "$out/$set/meshes"/*.off "$shared/$shared_set/meshes"/*.off; do
    [ -e "$t" ] || continue; echo "$(verts "$t") $(basename "$t" .off | sed 's/[0-9]*$//') $t"; done)
  templates=$(awk '{ n[$2 " " $1]++ } END { for (k in n) print n[k], k }' <<< "$counts" |
    sort -k1,1nr | awk '!seen[$2]++ { print $2, $3 }')
  while read -r n class m; do
    [ "$(dirname "$m")" = "$out/$set/meshes" ] || continue
    template=$(awk -v c="$class" '$1 == c { print $2 }' <<< "$templates")
    if [ "$n" != "$template" ]; then
      echo "$set: left out $(basename "$m"): $n vertices, not the $class template's $template" >&2
      rm "$m"
    fi
  done <<< "$counts"
done
for set in shrec07 tosca scape; do
  echo "$set: $(ls "$out/$set/meshes" | wc -l) meshes in $out/$set/meshes"
done
