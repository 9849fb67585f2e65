#!/usr/bin/env python3
"""efference's PyTorch peer of the gated multi-modal forward model (docs/model.md).

It serves two purposes:
  * `efference bench train --peer` runs it to time the same training step in PyTorch
    (step + Adam update, batch 32) and prints one JSON object on stdout;
  * tests/nn/torch_peer_test.cpp (through tests/nn/torch_step.py) checks efference's loss and
    gradient against it in float64 with dropout off.

Run it with Debian's interpreter, which has python3-torch:

    /usr/bin/python3 bench/torch_peer.py --threads 1 --mode faithful --samples 4000

Modes:
  faithful  the authors' TensorFlow CustomModel.train_step = efference's as_coded():
            a dropout-off encoder pass gives the fusion weights w (constant) and the
            features f0 (with gradient); the model call (encoder pass A -> gate ->
            regulariser -> main decoder, encoder pass B -> three aux decoders); the loss
            SE_main + alpha sum_k w_k SE_aux_k + SE(main_decoder(sum_k regul(w)_k f0_k)).
  lean      the step as the paper describes it, with the authors' regulariser: one dropout
            encoder pass feeds the gate, the main fusion and the aux heads; w of the aux
            term is detached. `bench train` pairs it with the paper preset.
Both have separate aux decoders (504,255 parameters).

The parameters are one ordered table with efference's tensor names and layouts (dense
kernels (in, out) like Keras, conv kernels (cout, cin, 3, 3) like PyTorch, the visual dense
reading the 4x4x32 map in NHWC order), so a flat efference buffer maps onto it by
concatenation. The model is written functionally over that table.

FLOPs are counted, not assumed: every convolution and dense product the step executes adds
its multiply-accumulates per sample to the forward count, and, when autograd records it, once
more for the weight gradient and once more for the input gradient if its input needs one.
Elementwise work (activations, pooling, dropout, loss) is not counted, as in efference's
Model::train_flops_per_sample, which this count must equal (tests/nn/torch_peer_test.cpp).
"""
import argparse
import json
import math
import resource
import time

import torch
import torch.nn.functional as F

ALPHA = 0.5  # weight of the auxiliary losses
BETA = 0.05  # strength of the fusion-activity regulariser
P_DROP = 0.4
JOINTS = 16  # proprioception and motor command width
FEATURE = 256
IMAGE = 32
BATCH = 32

VISUAL_CHANNELS = [1, 8, 8, 16, 16, 32]
VECTOR_WIDTHS = [JOINTS, 2 * JOINTS, 4 * JOINTS, 8 * JOINTS, FEATURE]
DECODERS = ["decoder", "aux_visual.decoder", "aux_proprio.decoder", "aux_motor.decoder"]


def layout():
    """(name, shape) of every tensor, in efference's flat order (nn::ParamLayout, Separate)."""
    table = []

    def conv(name, cin, cout):
        table.extend([(name + ".kernel", (cout, cin, 3, 3)), (name + ".bias", (cout,))])

    def dense(name, n_in, n_out):
        table.extend([(name + ".kernel", (n_in, n_out)), (name + ".bias", (n_out,))])

    for i in range(5):
        conv(f"visual.conv{i + 1}", VISUAL_CHANNELS[i], VISUAL_CHANNELS[i + 1])
    dense("visual.dense", 4 * 4 * VISUAL_CHANNELS[-1], FEATURE)
    for branch in ("proprio", "motor"):
        for i in range(4):
            dense(f"{branch}.dense{i + 1}", VECTOR_WIDTHS[i], VECTOR_WIDTHS[i + 1])
    dense("gate.dense16", 3 * FEATURE, 16)
    dense("gate.dense3", 16, 3)
    for d in DECODERS:
        dense(d + ".dense", FEATURE, 256)
        conv(d + ".conv1", 1, 8)
        conv(d + ".conv2", 8, 1)
    return table


def init_params(seed, dtype=torch.float32):
    """Keras defaults: Glorot-uniform kernels, zero biases."""
    g = torch.Generator().manual_seed(seed)
    params = {}
    for name, shape in layout():
        if name.endswith(".bias"):
            t = torch.zeros(shape, dtype=dtype)
        else:
            # Glorot's fans: (in, out) for dense; channels x receptive field for conv.
            if len(shape) == 2:
                fan_in, fan_out = shape
            else:
                fan_in, fan_out = shape[1] * 9, shape[0] * 9
            limit = math.sqrt(6.0 / (fan_in + fan_out))
            t = (torch.rand(shape, generator=g, dtype=dtype) * 2 - 1) * limit
        params[name] = t.requires_grad_()
    return params


def params_from_flat(flat):
    """A flat efference parameter buffer (1-D tensor) as the peer's table."""
    params, off = {}, 0
    for name, shape in layout():
        n = math.prod(shape)
        params[name] = flat[off:off + n].reshape(shape).clone().requires_grad_()
        off += n
    if off != flat.numel():
        raise ValueError(f"flat buffer has {flat.numel()} values, the layout {off}")
    return params


def flat_grads(params):
    return torch.cat([params[name].grad.reshape(-1) for name, _ in layout()])


class Peer:
    """The model over a parameter table, counting the MACs of the products it runs."""

    def __init__(self, params, p_drop=P_DROP):
        self.p = params
        self.p_drop = p_drop
        self.fwd_macs = 0
        self.bwd_macs = 0

    def _count(self, macs, x):
        """`macs`: one sample's multiply-accumulates of a product whose input is x."""
        self.fwd_macs += macs
        if torch.is_grad_enabled():
            self.bwd_macs += macs  # weight gradient
            if x.requires_grad:
                self.bwd_macs += macs  # input gradient

    def conv(self, name, x):
        k = self.p[name + ".kernel"]
        cout, cin = k.shape[0], k.shape[1]
        self._count(x.shape[2] * x.shape[3] * cout * cin * 9, x)
        return F.conv2d(x, k, self.p[name + ".bias"], padding=1)

    def dense(self, name, x):
        k = self.p[name + ".kernel"]
        self._count(k.shape[0] * k.shape[1], x)
        return x @ k + self.p[name + ".bias"]

    def drop(self, x, on):
        return F.dropout(x, self.p_drop, training=True) if on and self.p_drop > 0 else x

    def visual(self, img, dropout):
        x = self.drop(F.relu(self.conv("visual.conv1", img)), dropout)
        x = self.drop(F.relu(self.conv("visual.conv2", x)), dropout)
        x = self.drop(F.max_pool2d(x, 2), dropout)
        x = self.drop(F.relu(self.conv("visual.conv3", x)), dropout)
        x = self.drop(F.relu(self.conv("visual.conv4", x)), dropout)
        x = self.drop(F.max_pool2d(x, 2), dropout)
        x = self.drop(F.relu(self.conv("visual.conv5", x)), dropout)
        x = F.max_pool2d(x, 2)  # the last pool has no dropout
        x = x.permute(0, 2, 3, 1).reshape(x.shape[0], -1)  # NHWC flatten, as the layout reads
        return F.relu(self.dense("visual.dense", x))

    def vector(self, branch, x, dropout):
        for i in range(1, 4):
            x = self.drop(F.relu(self.dense(f"{branch}.dense{i}", x)), dropout)
        return F.relu(self.dense(f"{branch}.dense4", x))

    def encode(self, img, joints, commands, dropout):
        return (self.visual(img, dropout), self.vector("proprio", joints, dropout),
                self.vector("motor", commands, dropout))

    def gate(self, f):
        h = self.dense("gate.dense16", torch.cat(f, dim=1))  # linear
        return torch.softmax(torch.sigmoid(self.dense("gate.dense3", h)), dim=1)

    def decode(self, prefix, z):
        x = F.relu(self.dense(prefix + ".dense", z)).reshape(-1, 1, 16, 16)
        x = F.relu(self.conv(prefix + ".conv1", x))
        x = F.interpolate(x, scale_factor=2, mode="nearest")
        return F.relu(self.conv(prefix + ".conv2", x))

    @staticmethod
    def fuse(f, w):
        return f[0] * w[:, 0:1] + f[1] * w[:, 1:2] + f[2] * w[:, 2:3]


def regularise(w):
    """The authors' fusion-activity layer: w - mean_batch(beta (w - sigmoid(exp(-w^2)))^2),
    its target computed from w itself (with gradient)."""
    return w - (BETA * (w - torch.sigmoid(torch.exp(-w * w))) ** 2).mean(dim=0, keepdim=True)


def se(pred, target):
    """Squared error per sample, summed over the pixels: (B,)."""
    return ((pred - target) ** 2).flatten(1).sum(dim=1)


def aux_term(m, f, w, target):
    """alpha * sum_k w_k SE_aux_k per sample, the aux heads decoding the unweighted f_k."""
    heads = DECODERS[1:]
    return ALPHA * sum(w[:, k] * se(m.decode(heads[k], f[k]), target) for k in range(3))


def loss_faithful(m, img, joints, commands, target):
    f0 = m.encode(img, joints, commands, dropout=False)
    with torch.no_grad():
        w = m.gate(f0)
    fa = m.encode(img, joints, commands, dropout=True)  # pass A
    main = se(m.decode("decoder", m.fuse(fa, regularise(m.gate(fa)))), target)
    fb = m.encode(img, joints, commands, dropout=True)  # pass B: new masks
    custom = se(m.decode("decoder", m.fuse(f0, regularise(w))), target)
    return (main + aux_term(m, fb, w, target) + custom).sum()


def loss_lean(m, img, joints, commands, target):
    f = m.encode(img, joints, commands, dropout=True)
    w = m.gate(f)
    main = se(m.decode("decoder", m.fuse(f, regularise(w))), target)
    return (main + aux_term(m, f, w.detach(), target)).sum()


LOSSES = {"faithful": loss_faithful, "lean": loss_lean}


def gradient(m, mode, img, joints, commands, target):
    """Loss (sum over batch and pixels) and its gradient into every parameter's .grad."""
    for t in m.p.values():
        t.grad = None
    loss = LOSSES[mode](m, img, joints, commands, target)
    loss.backward()
    return loss.detach()


def flops_per_sample(m):
    """FLOPs (2 x MACs) per sample of the products counted since the counters were reset."""
    return 2 * (m.fwd_macs + m.bwd_macs)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--mode", choices=sorted(LOSSES), default="faithful")
    ap.add_argument("--samples", type=int, default=4000, help="timed training samples")
    ap.add_argument("--warmup", type=int, default=10, help="untimed warm-up steps")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    torch.set_num_threads(max(1, a.threads))
    torch.manual_seed(a.seed)
    m = Peer(init_params(a.seed))
    # Keras' Adam defaults, as efference's optimiser.
    opt = torch.optim.Adam(m.p.values(), lr=1e-3, betas=(0.9, 0.999), eps=1e-7)
    n = max(BATCH, a.samples)
    # The value ranges of efference's bench: inputs uniform in [0, 1], flow in [0, 0.05].
    img = torch.rand(n, 1, IMAGE, IMAGE)
    joints, commands = torch.rand(n, JOINTS), torch.rand(n, JOINTS)
    target = 0.05 * torch.rand(n, 1, IMAGE, IMAGE)

    def step(s, e):
        gradient(m, a.mode, img[s:e], joints[s:e], commands[s:e], target[s:e])
        opt.step()

    m.fwd_macs = m.bwd_macs = 0
    step(0, BATCH)  # counted, untimed
    flops = flops_per_sample(m)
    for k in range(a.warmup):
        s = (k * BATCH) % (n - BATCH + 1)
        step(s, s + BATCH)
    seconds = 0.0
    for s in range(0, n, BATCH):
        t0 = time.perf_counter()
        step(s, min(n, s + BATCH))
        seconds += time.perf_counter() - t0
    print(json.dumps({
        "peer": "pytorch", "torch": torch.__version__, "mode": a.mode, "threads": a.threads,
        "samples": n, "seconds": seconds, "samples_per_s": n / seconds,
        "params": sum(t.numel() for t in m.p.values()), "flops_per_sample": flops,
        "gflops": flops * n / seconds / 1e9,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


if __name__ == "__main__":
    main()
