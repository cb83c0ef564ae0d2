#!/bin/bash
# A sweep spread over machines with GNU parallel over ssh: one shard per job, the shards' directories
# copied back, then merged here.
#
#   docs/sweep-parallel.sh docs/sweep-example.toml runs/my-sweep 8 hosts.txt
#
# hosts.txt lists ssh logins, one per line (GNU parallel's --sshloginfile; ":" is this machine), each
# with `ctf` on its PATH. Without a hosts file every shard runs here. Running the script again resumes
# the shards that did not finish.
set -euo pipefail
SWEEP=${1:?usage: sweep-parallel.sh SWEEP.toml OUT SHARDS [HOSTS]}
OUT=${2:?usage: sweep-parallel.sh SWEEP.toml OUT SHARDS [HOSTS]}
N=${3:?usage: sweep-parallel.sh SWEEP.toml OUT SHARDS [HOSTS]}
HOSTS=${4:-}
CTF=${CTF:-ctf}
mkdir -p "$OUT"
# every job runs in the login's home directory (here: this directory) with the sweep file beside it
cp "$SWEEP" ctf-sweep.toml
LOGINS=(-S :)
[ -n "$HOSTS" ] && LOGINS=(--sshloginfile "$HOSTS" --basefile ctf-sweep.toml --return "ctf-shard-{}" --cleanup)
parallel --jobs 1 --workdir . "${LOGINS[@]}" \
  "R=; [ -f ctf-shard-{}/sweep.json ] && R=--resume; $CTF sweep ctf-sweep.toml --shard {}/$N --out ctf-shard-{} --quiet \$R" \
  ::: $(seq 1 "$N")
rm -f ctf-sweep.toml
for k in $(seq 1 "$N"); do
  rm -rf "$OUT/shard-$k"
  mv "ctf-shard-$k" "$OUT/shard-$k"
done
"$CTF" sweep --merge "$OUT"/shard-* --out "$OUT"
