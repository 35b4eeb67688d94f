#!/usr/bin/env bash
# Distributed training with torchrun (one process per GPU, or per CPU worker with gloo).
#   bash tools/dist_train.sh CONFIG NUM_PROCS [train.py flags ...]
# Python: $PYTHON if set, else the checkout's .venv (tools/bootstrap.sh), else python3.
set -euo pipefail
CONFIG=$1
NPROC=$2
NNODES=${NNODES:-1}
NODE_RANK=${NODE_RANK:-0}
PORT=${PORT:-29500}
MASTER_ADDR=${MASTER_ADDR:-127.0.0.1}
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ -z "${PYTHON:-}" ]]; then
    if [[ -x "$here/../.venv/bin/python" ]]; then PYTHON="$here/../.venv/bin/python"
    else PYTHON=python3; fi
fi
PYTHONPATH="$here/..${PYTHONPATH:+:$PYTHONPATH}" \
"$PYTHON" -m torch.distributed.run \
    --nnodes="$NNODES" --node_rank="$NODE_RANK" --master_addr="$MASTER_ADDR" \
    --nproc_per_node="$NPROC" --master_port="$PORT" \
    "$here/train.py" "$CONFIG" --launcher pytorch "${@:3}"
