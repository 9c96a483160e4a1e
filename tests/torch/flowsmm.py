"""FlowSMM (lib/model, described in lib/model/config.h) in eager PyTorch: the same
architecture and maths as the C++ svr::Flow, for golden outputs
(tests/fixtures/golden/make_flow_golden.py) and speed comparisons (tests/bench/torch_bench.py).

Parameters carry the canonical names of the C++ ParameterSet ("steps.0.coupling.input.weight"),
in its creation order and with its shapes, so they can be exchanged (see named_parameters_canonical,
load_canonical, from_model_file). What is fixed rather than trained (the 1x1 linears'
permutations and signs, the latent means) is derived from the seed exactly as the C++ derives it
(libstdc++'s mt19937_64 and normal_distribution, Householder QR, partial-pivot LU). The trainable
initial values follow the C++ (zeros, ones, the LU of the rotation) except the Xavier-uniform
draws, which are torch's (the C++ seeds them by std::hash of the name).

Rows are modelled frames, sequence-major: num_sequences blocks of frames_per_sequence
consecutive frames. The module computes in the dtype of its parameters (flow.double() gives
float64 references); like ad::inverse, matrix inverses are taken in float64.

Use /usr/bin/python3 (Debian's PyTorch).
"""
import ctypes
import ctypes.util
import dataclasses
import json
import math

import numpy as np
import torch

LATENTS = ("student-t-mixture", "gaussian-mixture", "gaussian")


@dataclasses.dataclass
class FlowConfig:
    pose_size: int = 63
    displacement_size: int = 3
    num_styles: int = 1
    num_contents: int = 1
    context_frames: int = 10
    num_steps: int = 8
    context_width: int = 128
    model_width: int = 64
    num_heads: int = 8
    num_layers: int = 2
    feedforward_width: int = 128
    scale_bound: float = 2.0
    latent: str = "student-t-mixture"
    degrees_of_freedom: float = 50.0
    multi_actnorm: bool = True
    local_attention: bool = True
    linear_step: bool = True
    seed: int = 1

    @property
    def lower_size(self):
        return self.pose_size // 2

    @property
    def upper_size(self):
        return self.pose_size - self.lower_size

    @property
    def head_width(self):
        return self.model_width // self.num_heads

    @property
    def condition_size(self):
        tau = self.context_frames
        return tau * self.pose_size + (tau + 1) * self.displacement_size + self.num_styles + self.num_contents

    def validate(self):
        assert self.pose_size >= 2 and self.displacement_size >= 0
        assert self.num_styles >= 1 and self.num_contents >= 1 and self.context_frames >= 1
        assert self.num_steps >= 1 and self.num_layers >= 1
        assert self.num_heads >= 1 and self.model_width % self.num_heads == 0
        assert self.context_width >= 1 and self.feedforward_width >= 1
        assert self.scale_bound > 0 and self.degrees_of_freedom > 0 and self.latent in LATENTS

    @staticmethod
    def preset(name, **overrides):
        presets = {
            "default": {},
            "paper": dict(num_steps=16, model_width=128, context_width=256, feedforward_width=256),
            "tiny": dict(num_steps=2, model_width=16, num_heads=2, num_layers=1, context_width=16,
                         feedforward_width=16),
        }
        return FlowConfig(**{**presets[name], **overrides})

    def to_json(self):  # as formats/model_file.cpp's config_to_json
        return json.dumps(dataclasses.asdict(self))

    @staticmethod
    def from_json(text):
        fields = {f.name for f in dataclasses.fields(FlowConfig)}
        return FlowConfig(**{k: v for k, v in json.loads(text).items() if k in fields})


# --- The C++ seeded draws (libstdc++) -------------------------------------------------------

_MASK64 = (1 << 64) - 1


class MT19937_64:
    """std::mt19937_64."""

    def __init__(self, seed):
        self.state = [seed & _MASK64]
        for i in range(1, 312):
            previous = self.state[-1]
            self.state.append((6364136223846793005 * (previous ^ (previous >> 62)) + i) & _MASK64)
        self.index = 312

    def __call__(self):
        if self.index >= 312:
            mt = self.state
            for i in range(312):
                x = (mt[i] & 0xFFFFFFFF80000000) | (mt[(i + 1) % 312] & 0x7FFFFFFF)
                mt[i] = mt[(i + 156) % 312] ^ (x >> 1) ^ (0xB5026F5AA96619E9 if x & 1 else 0)
            self.index = 0
        y = self.state[self.index]
        self.index += 1
        y ^= (y >> 29) & 0x5555555555555555
        y ^= (y << 17) & 0x71D67FFFEDA60000
        y ^= (y << 37) & 0xFFF7EEE000000000
        y ^= y >> 43
        return y & _MASK64


def _round_to_float32(u):
    """An unsigned integer rounded to nearest-even at float32's 24 bits, as C++ converts it."""
    shift = u.bit_length() - 24
    if shift > 0:
        kept, rest, half = u >> shift, u & ((1 << shift) - 1), 1 << (shift - 1)
        if rest > half or (rest == half and kept & 1):
            kept += 1
        u = kept << shift
    return np.float32(u)


_libm = ctypes.CDLL(ctypes.util.find_library("m"))
_libm.logf.restype, _libm.logf.argtypes = ctypes.c_float, [ctypes.c_float]


def cpp_normal(seed, count, single=False):
    """The first `count` draws of std::normal_distribution<double> (or <float>) from
    std::mt19937_64(seed): libstdc++'s Marsaglia polar method over generate_canonical."""
    generator = MT19937_64(seed)
    if single:
        f32 = np.float32
        top = f32(2.0**64)
        below_one = np.nextafter(f32(1), f32(0))

        def uniform():
            r = _round_to_float32(generator()) / top
            return below_one if r >= 1 else r

        def polar():
            while True:
                x = f32(float(f32(2) * uniform()) - 1.0)
                y = f32(float(f32(2) * uniform()) - 1.0)
                r2 = x * x + y * y
                if not (r2 > 1 or r2 == 0):
                    break
            mult = np.sqrt(f32(-2) * f32(_libm.logf(r2)) / r2)
            return x * mult, y * mult
    else:
        def uniform():
            r = float(generator()) / 2.0**64
            return math.nextafter(1.0, 0.0) if r >= 1 else r

        def polar():
            while True:
                x, y = 2.0 * uniform() - 1.0, 2.0 * uniform() - 1.0
                r2 = x * x + y * y
                if not (r2 > 1 or r2 == 0):
                    break
            mult = math.sqrt(-2 * math.log(r2) / r2)
            return x * mult, y * mult
    out = []
    while len(out) < count:
        saved, first = polar()
        out += [first, saved]
    return np.array(out[:count], dtype=np.float32 if single else np.float64)


def cpp_invertible_linear_init(size, seed):
    """InvertibleLinear's fixed and initial parts for (size, seed): (row_order, sign, lower,
    upper, log_diagonal) with W = P L U as W = (L U)[row_order]."""
    gaussian = cpp_normal(seed, size * size).reshape(size, size, order="F")  # Eigen fills column-major
    q = np.linalg.qr(gaussian)[0]  # LAPACK's Householder convention is Eigen's
    a = q.astype(np.float32).astype(np.float64)
    perm = np.arange(size)
    for k in range(size):  # Eigen's PartialPivLU: P a = L U
        p = k + int(np.argmax(np.abs(a[k:, k])))
        a[[k, p]], perm[[k, p]] = a[[p, k]], perm[[p, k]]
        a[k + 1:, k] /= a[k, k]
        a[k + 1:, k + 1:] -= np.outer(a[k + 1:, k], a[k, k + 1:])
    diagonal = np.diag(a)
    return (np.argsort(perm), np.where(diagonal < 0, -1.0, 1.0).astype(np.float32),
            np.tril(a, -1).astype(np.float32), np.triu(a, 1).astype(np.float32),
            np.log(np.abs(diagonal)).astype(np.float32)[None, :])


def cpp_latent_means(config):
    if config.latent == "gaussian":
        return np.zeros((config.num_styles, config.pose_size), np.float32)
    seed = (config.seed * 0x9E3779B97F4A7C15 + 17) & _MASK64
    return cpp_normal(seed, config.num_styles * config.pose_size, single=True).reshape(
        config.num_styles, config.pose_size)  # ad::Matrix is row-major


# --- The flow -------------------------------------------------------------------------------

def gelu(x):  # ad::gelu: 0.5 x (1 + tanh(sqrt(2/pi) (x + 0.044715 x^3)))
    return torch.nn.functional.gelu(x, approximate="tanh")


def affine(x, weight, bias):  # x W + b, one op
    return torch.addmm(bias, x, weight)


def inverse64(m):  # ad::inverse: in double, rounded to the working type
    return torch.linalg.inv(m.double()).to(m.dtype)


def _layer_norm(x, gain, bias):
    return torch.nn.functional.layer_norm(x, x.shape[-1:], gain[0], bias[0], eps=1e-5)


class GenerationState:
    """Flow.inverse_next's state: per step and layer, the keys and values of the frames the
    next frame attends to (sequences x heads x frames x head_width, oldest first), and the
    parameters' inverse matrices, computed once (they do not change during generation)."""

    def __init__(self):
        self.keys, self.values, self.inverses, self.offsets = {}, {}, None, {}


class Flow(torch.nn.Module):
    def __init__(self, config):
        super().__init__()
        config.validate()
        self.config = c = config
        self.names = []  # canonical names, in the C++ creation order
        zeros, ones = torch.zeros, torch.ones

        def xavier(rows, cols):
            return torch.empty(rows, cols).uniform_(-1, 1) * math.sqrt(6 / (rows + cols))

        if c.linear_step:
            n, p = c.condition_size, c.pose_size
            self._add("linear_step.weight", zeros(n, p))
            self._add("linear_step.bias", zeros(1, p))
            self._add("linear_step.upper", zeros(p, p))
            self._add("linear_step.log_diagonal", zeros(1, p))
        self._add("context.weight", xavier(c.condition_size, c.context_width))
        self._add("context.bias", zeros(1, c.context_width))
        d, f, u = c.model_width, c.feedforward_width, c.upper_size
        for k in range(c.num_steps):
            at = f"steps.{k}"
            classes = c.num_styles if c.multi_actnorm else 1
            self._add(f"{at}.actnorm.bias", zeros(classes, c.pose_size))
            self._add(f"{at}.actnorm.log_scale", zeros(classes, c.pose_size))
            order, sign, lower, upper, log_diagonal = cpp_invertible_linear_init(
                c.pose_size, (c.seed * 1000003 + k) & _MASK64)
            self.register_buffer(f"row_order_{k}", torch.from_numpy(order))
            self.register_buffer(f"sign_{k}", torch.from_numpy(sign)[None, :])
            self._add(f"{at}.linear.lower", torch.from_numpy(lower))
            self._add(f"{at}.linear.upper", torch.from_numpy(upper))
            self._add(f"{at}.linear.log_diagonal", torch.from_numpy(log_diagonal))
            for l in range(c.num_layers):
                lat = f"{at}.coupling.transformer.layers.{l}"
                self._add(f"{lat}.norm1.gain", ones(1, d))
                self._add(f"{lat}.norm1.bias", zeros(1, d))
                self._add(f"{lat}.attention.qkv.weight", xavier(d, 3 * d))
                self._add(f"{lat}.attention.qkv.bias", zeros(1, 3 * d))
                self._add(f"{lat}.attention.out.weight", xavier(d, d))
                self._add(f"{lat}.attention.out.bias", zeros(1, d))
                self._add(f"{lat}.attention.position_bias", zeros(c.num_heads, c.context_frames + 1))
                self._add(f"{lat}.norm2.gain", ones(1, d))
                self._add(f"{lat}.norm2.bias", zeros(1, d))
                self._add(f"{lat}.feedforward.hidden.weight", xavier(d, f))
                self._add(f"{lat}.feedforward.hidden.bias", zeros(1, f))
                self._add(f"{lat}.feedforward.output.weight", xavier(f, d))
                self._add(f"{lat}.feedforward.output.bias", zeros(1, d))
            self._add(f"{at}.coupling.input.weight", xavier(c.lower_size + c.context_width, d))
            self._add(f"{at}.coupling.input.bias", zeros(1, d))
            self._add(f"{at}.coupling.norm.gain", ones(1, d))
            self._add(f"{at}.coupling.norm.bias", zeros(1, d))
            self._add(f"{at}.coupling.output.weight", zeros(d, 2 * u))
            self._add(f"{at}.coupling.output.bias", zeros(1, 2 * u))
        self.register_buffer("latent_means", torch.from_numpy(cpp_latent_means(c)))

    def _add(self, name, value):
        self.names.append(name)
        self.register_parameter(name.replace(".", "__"), torch.nn.Parameter(value.float()))

    def p(self, name):
        return getattr(self, name.replace(".", "__"))

    # Exchange with the C++ ParameterSet and model files.
    def named_parameters_canonical(self):
        return [(name, self.p(name)) for name in self.names]

    @torch.no_grad()
    def load_canonical(self, tensors, latent_means=None):
        """tensors: canonical name -> array; every parameter must be there, with its shape."""
        missing = [n for n in self.names if n not in tensors]
        assert not missing, f"missing parameters: {missing}"
        for name in self.names:
            value = torch.as_tensor(np.asarray(tensors[name]))
            assert value.shape == self.p(name).shape, f"{name}: {tuple(value.shape)}"
            self.p(name).copy_(value)
        if latent_means is not None:
            self.latent_means.copy_(torch.as_tensor(np.asarray(latent_means)))

    @staticmethod
    def from_model_file(path):
        archive = np.load(path)
        flow = Flow(FlowConfig.from_json(str(archive["config"])))
        flow.load_canonical({n[len("param/"):]: archive[n] for n in archive.files if n.startswith("param/")},
                            archive["latent_means"])
        return flow

    # Blocks.
    def _classes(self, styles):
        return styles if self.config.multi_actnorm else torch.zeros_like(styles)

    def context_code(self, condition):
        return gelu(affine(condition, self.p("context.weight"), self.p("context.bias")))

    def _linear_step_matrices(self):
        upper = torch.triu(self.p("linear_step.upper"), 1)
        whitening = upper + torch.diag(torch.exp(self.p("linear_step.log_diagonal"))[0])
        return self.p("linear_step.weight"), self.p("linear_step.bias"), whitening

    def _linear_weight(self, k):
        at = f"steps.{k}.linear"
        size = self.config.pose_size
        eye = torch.eye(size, dtype=self.p(f"{at}.lower").dtype)
        lower = torch.tril(self.p(f"{at}.lower"), -1) + eye
        upper = torch.triu(self.p(f"{at}.upper"), 1) + torch.diag(
            (torch.exp(self.p(f"{at}.log_diagonal")) * getattr(self, f"sign_{k}"))[0])
        return (lower @ upper)[getattr(self, f"row_order_{k}")]

    def _window(self, frames):
        return self.config.context_frames if self.config.local_attention else frames - 1

    def _attention(self, q, k, v, position_bias, sequences, frames):
        """Causal local attention (ad::local_attention, model/autodiff.h) over each sequence's frames: frame t
        attends t - window .. t with scores q.k / sqrt(head_width) + bias[h, min(t - j, last)]."""
        heads, hw = self.config.num_heads, self.config.head_width

        def split(m):  # rows x width -> sequences x heads x frames x head_width
            return m.reshape(sequences, frames, heads, hw).transpose(1, 2)

        scores = split(q) @ split(k).transpose(-1, -2) * (1 / math.sqrt(hw))
        t = torch.arange(frames)
        offset = t[:, None] - t[None, :]
        scores = scores + position_bias[:, offset.clamp(0, position_bias.shape[1] - 1)]
        allowed = (offset >= 0) & (offset <= self._window(frames))
        weights = torch.softmax(scores.masked_fill(~allowed, float("-inf")), dim=-1)
        return (weights @ split(v)).transpose(1, 2).reshape(sequences * frames, heads * hw)

    def _layer(self, at, x, attend):
        d = self.config.model_width
        qkv = affine(_layer_norm(x, self.p(f"{at}.norm1.gain"), self.p(f"{at}.norm1.bias")),
                     self.p(f"{at}.attention.qkv.weight"), self.p(f"{at}.attention.qkv.bias"))
        attended = attend(qkv[:, :d], qkv[:, d:2 * d], qkv[:, 2 * d:], self.p(f"{at}.attention.position_bias"))
        x = x + affine(attended, self.p(f"{at}.attention.out.weight"), self.p(f"{at}.attention.out.bias"))
        hidden = gelu(affine(_layer_norm(x, self.p(f"{at}.norm2.gain"), self.p(f"{at}.norm2.bias")),
                             self.p(f"{at}.feedforward.hidden.weight"), self.p(f"{at}.feedforward.hidden.bias")))
        return x + affine(hidden, self.p(f"{at}.feedforward.output.weight"), self.p(f"{at}.feedforward.output.bias"))

    def _shift_and_log_scale(self, k, lower, code, transform):
        at = f"steps.{k}.coupling"
        tokens = affine(torch.cat([lower, code], 1), self.p(f"{at}.input.weight"), self.p(f"{at}.input.bias"))
        for l in range(self.config.num_layers):
            tokens = transform(f"{at}.transformer.layers.{l}", l, tokens)
        hidden = _layer_norm(tokens, self.p(f"{at}.norm.gain"), self.p(f"{at}.norm.bias"))
        out = affine(hidden, self.p(f"{at}.output.weight"), self.p(f"{at}.output.bias"))
        u, bound = self.config.upper_size, float(np.float32(self.config.scale_bound))
        return out[:, :u], torch.tanh(out[:, u:] * (1 / bound)) * bound

    def _coupling_network(self, k, lower, code, layout):
        sequences, frames = layout

        def transform(at, _, x):
            return self._layer(at, x, lambda q, kk, v, b: self._attention(q, kk, v, b, sequences, frames))

        return self._shift_and_log_scale(k, lower, code, transform)

    # The flow.
    def forward(self, x, condition, styles, layout):
        """x: rows x pose_size -> (z, log_det), log_det a vector of rows."""
        c = self.config
        code, classes = self.context_code(condition), self._classes(styles)
        log_det = torch.zeros(x.shape[0], dtype=x.dtype)
        h = x
        if c.linear_step:
            weight, bias, whitening = self._linear_step_matrices()
            h = (h - (condition @ weight + bias)) @ whitening
            log_det = log_det + self.p("linear_step.log_diagonal").sum()
        for k in range(c.num_steps):
            log_scale = self.p(f"steps.{k}.actnorm.log_scale")[classes]
            h = (h + self.p(f"steps.{k}.actnorm.bias")[classes]) * torch.exp(log_scale)
            log_det = log_det + log_scale.sum(1)
            h = h @ self._linear_weight(k)
            log_det = log_det + self.p(f"steps.{k}.linear.log_diagonal").sum()
            lower = h[:, :c.lower_size]
            shift, log_scale = self._coupling_network(k, lower, code, layout)
            h = torch.cat([lower, (h[:, c.lower_size:] + shift) * torch.exp(log_scale)], 1)
            log_det = log_det + log_scale.sum(1)
        return h, log_det

    def _inverse_matrices(self):
        c = self.config
        linear_step = inverse64(self._linear_step_matrices()[2]) if c.linear_step else None
        return linear_step, [inverse64(self._linear_weight(k)) for k in range(c.num_steps)]

    def _inverse_from(self, z, condition, styles, coupling_inverse, inverses):
        c = self.config
        code, classes = self.context_code(condition), self._classes(styles)
        linear_step_inverse, linear_inverses = inverses
        h = z
        for k in reversed(range(c.num_steps)):
            lower = h[:, :c.lower_size]
            shift, log_scale = coupling_inverse(k, lower, code)
            h = torch.cat([lower, h[:, c.lower_size:] * torch.exp(-log_scale) - shift], 1)
            h = h @ linear_inverses[k]
            h = h * torch.exp(-self.p(f"steps.{k}.actnorm.log_scale")[classes]) - \
                self.p(f"steps.{k}.actnorm.bias")[classes]
        if c.linear_step:
            h = h @ linear_step_inverse + (condition @ self.p("linear_step.weight") + self.p("linear_step.bias"))
        return h

    def inverse(self, z, condition, styles, layout):
        """latent -> data over whole sequences (differentiable)."""
        return self._inverse_from(z, condition, styles, lambda k, lower, code: self._coupling_network(
            k, lower, code, layout), self._inverse_matrices())

    def inverse_next(self, z, condition, styles, state):
        """Generation: the inverse for one new frame of each of a batch of sequences (rows),
        equal to inverse() of the whole sequences at their last frame; `state` keeps the
        attention caches. For inference (use under torch.no_grad)."""
        if state.inverses is None:
            state.inverses = self._inverse_matrices()
        heads, hw, window = self.config.num_heads, self.config.head_width, self.config.context_frames
        local = self.config.local_attention

        def coupling_inverse(k, lower, code):
            def transform(at, l, x):
                def attend(q, key, value, position_bias):
                    sequences = q.shape[0]
                    key, value = key.view(sequences, heads, 1, hw), value.view(sequences, heads, 1, hw)
                    keys, values = state.keys.get((k, l)), state.values.get((k, l))
                    if keys is None:
                        keys, values = key, value
                    elif local and keys.shape[2] == window + 1:
                        keys, values = torch.cat([keys[:, :, 1:], key], 2), torch.cat([values[:, :, 1:], value], 2)
                    else:
                        keys, values = torch.cat([keys, key], 2), torch.cat([values, value], 2)
                    state.keys[(k, l)], state.values[(k, l)] = keys, values
                    n = keys.shape[2]
                    if n not in state.offsets:  # the bias column of each cached frame, newest last
                        state.offsets[n] = (n - 1 - torch.arange(n)).clamp(max=position_bias.shape[1] - 1)
                    scores = q.view(sequences, heads, 1, hw) @ keys.transpose(-1, -2) * (1 / math.sqrt(hw))
                    weights = torch.softmax(scores + position_bias[:, None, state.offsets[n]], dim=-1)
                    return (weights @ values).view(sequences, heads * hw)

                return self._layer(at, x, attend)

            return self._shift_and_log_scale(k, lower, code, transform)

        return self._inverse_from(z, condition, styles, coupling_inverse, state.inverses)

    # The latent.
    def log_density(self, z, styles):
        c = self.config
        d = z.shape[1]
        squared = ((z - self.latent_means.to(z.dtype)[styles]) ** 2).sum(1)
        if c.latent == "student-t-mixture":
            nu = float(np.float32(c.degrees_of_freedom))
            normaliser = math.lgamma((nu + d) / 2) - math.lgamma(nu / 2) - d / 2 * math.log(nu * math.pi)
            return torch.log1p(squared / nu) * (-(nu + d) / 2) + normaliser
        return -0.5 * squared - d / 2 * math.log(2 * math.pi)

    def negative_log_likelihood(self, x, condition, styles, layout):
        z, log_det = self.forward(x, condition, styles, layout)
        return -(self.log_density(z, styles) + log_det)

    def sample(self, styles, temperature=1.0, generator=None):
        """One latent per style index: Latent::sample's distribution, torch's draws (`generator`
        for the Gaussian part only)."""
        c = self.config
        means = self.latent_means[styles]
        noise = torch.randn(means.shape, generator=generator)
        if c.latent == "student-t-mixture":
            nu = c.degrees_of_freedom
            chi_squared = torch.distributions.Chi2(torch.tensor(float(nu))).sample((len(styles), 1))
            noise = noise * torch.sqrt(nu / chi_squared)
        return means + temperature * noise
