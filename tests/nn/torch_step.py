#!/usr/bin/env python3
"""Runs one PyTorch training step in float64 with dropout off on parameters and a batch
written by torch_peer_test.cpp, and writes back the summed loss and the gradient in
efference's flat parameter layout (WORK_DIR/grads.bin).

Usage: torch_step.py IMPL SCRIPT WORK_DIR MODE(faithful|lean) B
  IMPL peer:      SCRIPT is the project's bench/torch_peer.py (always run);
  IMPL reference: SCRIPT is ../shared/bench/torch_reference.py, an independent PyTorch model
                  that team machines have (the test runs it too where it exists)."""
import importlib.util
import sys

import numpy as np
import torch

impl, script, work, mode, B = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
spec = importlib.util.spec_from_file_location("peer_under_test", script)
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
torch.set_num_threads(1)

flat = np.fromfile(work + "/params.bin", dtype=np.float64)
batch = np.fromfile(work + "/batch.bin", dtype=np.float64)
img = torch.from_numpy(batch[:B * 1024].reshape(B, 1, 32, 32).copy())
j = torch.from_numpy(batch[B * 1024:B * 1040].reshape(B, 16).copy())
c = torch.from_numpy(batch[B * 1040:B * 1056].reshape(B, 16).copy())
y = torch.from_numpy(batch[B * 1056:B * 2080].reshape(B, 1, 32, 32).copy())

if impl == "peer":
    m = mod.Peer(mod.params_from_flat(torch.from_numpy(flat.copy())), p_drop=0.0)
    loss = float(mod.gradient(m, mode, img, j, c, y))
    grads = mod.flat_grads(m.p).numpy()
elif impl == "reference":
    # Its Linear weights are (out, in) where efference stores (in, out); its parameters come
    # in efference's order.
    mod.P_DROP = 0.0
    model = mod.GatedForwardModel().double()
    named = list(model.named_parameters())
    off = 0
    for _, p in named:
        n = p.numel()
        v = torch.from_numpy(flat[off:off + n].copy())
        if p.dim() == 2:
            v = v.view(p.shape[1], p.shape[0]).t()
        p.data.copy_(v.reshape(p.shape))
        off += n
    assert off == flat.size, (off, flat.size)
    opt = torch.optim.SGD(model.parameters(), lr=0.0)
    step = mod.train_step_faithful if mode == "faithful" else mod.train_step_lean
    loss = float(step(model, opt, img, j, c, y)) * B * 1024  # it returns the mean
    grads = np.concatenate([(p.grad.t() if p.dim() == 2 else p.grad).contiguous().numpy().ravel()
                            for _, p in named])
else:
    sys.exit("IMPL must be peer or reference")
np.concatenate([[loss], grads]).astype(np.float64).tofile(work + "/grads.bin")
