#!/usr/bin/env python3
"""Runs the peer's training step (shared/bench/torch_reference.py) in float64 with dropout
off on parameters and a batch written by torch_peer_test.cpp, and writes back the summed
loss and the gradient in efference's flat parameter layout.
Usage: torch_step.py SHARED_DIR WORK_DIR MODE(faithful|lean) B"""
import sys
import numpy as np

shared, work, mode, B = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
sys.path.insert(0, shared + "/bench")
import torch
import torch_reference as ref

ref.P_DROP = 0.0
torch.set_num_threads(1)
model = ref.GatedForwardModel().double()
flat = np.fromfile(work + "/params.bin", dtype=np.float64)
off = 0
params = list(model.named_parameters())
for name, p in params:
    n = p.numel()
    v = torch.from_numpy(flat[off:off + n].copy())
    if p.dim() == 2:  # Linear (out, in); efference stores (in, out)
        v = v.view(p.shape[1], p.shape[0]).t()
    p.data.copy_(v.reshape(p.shape))
    off += n
assert off == flat.size, (off, flat.size)
batch = np.fromfile(work + "/batch.bin", dtype=np.float64)
img = torch.from_numpy(batch[:B * 1024].reshape(B, 1, 32, 32).copy())
j = torch.from_numpy(batch[B * 1024:B * 1040].reshape(B, 16).copy())
c = torch.from_numpy(batch[B * 1040:B * 1056].reshape(B, 16).copy())
y = torch.from_numpy(batch[B * 1056:B * 2080].reshape(B, 1, 32, 32).copy())
opt = torch.optim.SGD(model.parameters(), lr=0.0)
step = ref.train_step_faithful if mode == "faithful" else ref.train_step_lean
mean = step(model, opt, img, j, c, y)
out = [np.array([float(mean) * B * 1024])]
for name, p in params:
    g = p.grad.detach()
    if g.dim() == 2:
        g = g.t()
    out.append(g.contiguous().numpy().ravel())
np.concatenate(out).astype(np.float64).tofile(work + "/grads.bin")
