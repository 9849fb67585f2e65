#pragma once
// Forward/backward kernels of the forward model, templated on the scalar: float for
// training, double for gradient checks (the same code runs in both).
//
// Image tensors are per sample a stack of "padded planes": a channel of side n is stored in
// a (n+2) x (n+2) grid with a zero border, followed by slack (plane_size(n) scalars per
// channel). A 3x3 `same` convolution is then a sum of nine contiguous shifted vectors over
// the flat range [first(n), first(n) + span(n)); the outputs that land on border or slack
// positions are stored as zeros (masked) and the plane outside that range is zeroed, so every
// kernel reads zero borders and writes zero borders.
#include <cstddef>
#include <cstdint>

namespace efference::nn {

constexpr int round_up(int x, int m) { return (x + m - 1) / m * m; }
constexpr int pitch(int n) { return n + 2; }
// +80: vector blocks may run up to 63 scalars past the last interior pixel and read one
// row further; that stays inside the plane.
constexpr int plane_size(int n) { return round_up((n + 2) * (n + 2) + 80, 16); }
constexpr int interior_first(int n) { return pitch(n) + 1; }
constexpr int interior_span(int n) { return n * pitch(n); }

// Whether a kernel that writes padded planes also zeroes what lies outside their interior
// pixels. Kept: the buffer only ever holds planes of this side and every writer leaves the
// border alone, so the zeros it was allocated with are still there (the forward activations
// of a workspace, not the gradient scratch, which holds planes of every side).
// Unread: the caller reads nothing of the planes but their interior pixels, or overwrites
// the rest (relu_dropout_backward over whole planes, whose y is zero there), so a kernel
// leaves what lies outside the range it stores as it was: the gradient scratch, without
// clearing it for every layer.
enum class Border { Clear, Kept, Unread };

// Zero everything of a plane that is not an interior pixel (borders and slack).
template <class T>
void zero_border(T* planes, int count, int n);
// (S, n, n) dense -> (S, 1 plane) padded, and back.
template <class T>
void pack_planes(const T* src, int count, int n, T* dst);
template <class T>
void unpack_planes(const T* src, int count, int n, T* dst);

// in (S, cin planes n), w (cout, cin, 3, 3), b (cout) -> out (S, cout planes n) = relu(conv),
// or conv alone with relu = false
template <class T>
void conv3x3_forward(const T* in, int S, int cin, int cout, int n, const T* w, const T* b, T* out,
                     bool relu = true, Border border = Border::Clear);
// gout (S, cout planes n, zero borders), w -> gin (S, cin planes n). wt: cin*cout*9 scratch.
// next, next_count: a buffer the caller reads after this call, fetched into cache a few lines
// per register block while the convolution computes (the backward pass's layer inputs were
// written a whole phase earlier, and the weight gradient stalls on them).
template <class T>
void conv3x3_backward_data(const T* gout, int S, int cin, int cout, int n, const T* w, T* gin,
                           T* wt, Border border = Border::Clear, const T* next = nullptr,
                           std::size_t next_count = 0);
// dw (cout, cin, 3, 3) += sum_s corr(gout, in); db (cout) += sum gout. With assign, dw and db
// are written as if they had been zero (0 + sum): the buffers need not be cleared.
template <class T>
void conv3x3_backward_weights(const T* gout, const T* in, int S, int cin, int cout, int n, T* dw,
                              T* db, bool assign);

// After a ReLU (optionally followed by inverted dropout), y > 0 exactly where the
// derivative is nonzero, and there it is `scale` (1, or 1/(1-p) with dropout):
// g <- (y > 0) ? g * scale : 0.  Also re-zeroes borders, since y is zero there.
template <class T>
void relu_dropout_backward(T* g, const T* y, std::size_t count, T scale);

// Leaky ReLU in place, y <- y > 0 ? y : slope * y (zero borders stay zero), and its backward
// from the output: with slope > 0, y > 0 exactly where the input was, so
// g <- y > 0 ? g : slope * g.
template <class T>
void leaky_relu_forward(T* y, std::size_t count, T slope);
template <class T>
void leaky_relu_backward(T* g, const T* y, std::size_t count, T slope);

// Inverted dropout on the interior of planes (S, C, n) or on rows (S, len) (n = 0 means rows
// of `len` = C). Sample s uses key keys[s]; element e of the sample (logical index
// c*n*n + y*n + x, or the column) is kept iff (mix64(key + e) >> 32) >= threshold. With src,
// the planes' interiors are src's, masked (out of place).
std::uint32_t dropout_threshold(double p);
template <class T>
void dropout_planes(T* x, int S, int C, int n, const std::uint64_t* keys, std::uint32_t thr,
                    T scale, const T* src = nullptr);
template <class T>
void dropout_rows(T* x, int S, int len, int ld, const std::uint64_t* keys, std::uint32_t thr,
                  T scale);
// The mask itself (for reference tests): m[e] in {0, scale}.
template <class T>
void dropout_mask(std::uint64_t key, int count, std::uint32_t thr, T scale, T* m);

// in (S, C planes n) -> out (S, C planes n/2), max over 2x2
template <class T>
void maxpool2_forward(const T* in, int S, int C, int n, T* out);
// gin (S, C planes n) = route gout to the first maximum of each window of `in` (overwritten)
template <class T>
void maxpool2_backward(const T* gout, const T* in, int S, int C, int n, T* gin);
// maxpool2_backward, then relu_dropout_backward(gin, in, scale) in the same pass (the same
// bits as the two calls): for a pool whose input is a ReLU (and dropout) output. Training
// runs maxpool2_code_backward, which the tests hold to these bits.
template <class T>
void maxpool2_relu_backward(const T* gout, const T* in, int S, int C, int n, T* gin, T scale);
// maxpool2_forward, and per window a code byte (S, C, n/2, n/2): the position of the
// window's first maximum (0-3 in the order (0,0), (0,1), (1,0), (1,1), the order in which
// maxpool2_backward routes) plus kPoolCodePositive when that input is > 0. With the codes,
// maxpool2_code_backward gives the bits of maxpool2_relu_backward without reading `in`: the
// training step keeps the codes (a byte per window) instead of the pools' inputs.
inline constexpr int kPoolCodePositive = 4;
template <class T>
void maxpool2_forward_code(const T* in, int S, int C, int n, T* out, std::uint8_t* code,
                           Border border = Border::Clear);
template <class T>
void maxpool2_code_backward(const T* gout, const std::uint8_t* code, int S, int C, int n, T* gin,
                            T scale);
// in (S, C planes n) -> out (S, C planes 2n), nearest
template <class T>
void upsample2_forward(const T* in, int S, int C, int n, T* out, Border border = Border::Clear);
template <class T>
void upsample2_backward(const T* gout, int S, int C, int n, T* gin);

// X (S, in) with leading dim ldx, K (in, out) row-major, b (out) -> Y (S, out) ld ldy.
template <class T>
void dense_forward(const T* X, int ldx, int S, int in, int out, const T* K, const T* b, T* Y,
                   int ldy, bool relu);
// dY (S, out) (already multiplied by the activation derivative) -> dK += X^T dY,
// db += colsum dY, dX (= or +=, if accumulate) dY K^T (dK and dX may be null: the training
// step sums dK over its shards later, DenseWgrad). With assign_grads, dK and db are written
// as if they had been zero. Kt, if given, is K transposed by transpose_kernel: the same bits
// of dX, faster.
template <class T>
void dense_backward(const T* X, int ldx, const T* dY, int lddy, int S, int in, int out, const T* K,
                    T* dK, T* db, T* dX, int lddx, bool accumulate, bool assign_grads,
                    const T* Kt = nullptr);
// K (in, out) -> Kt, K^T in blocks of a vector's lanes VL of rows i: Kt[(i / VL) * out * VL +
// o * VL + i % VL] = K[i][o]. in must be a multiple of VL.
template <class T>
void transpose_kernel(const T* K, int in, int out, T* Kt);

// Fusion gate head: a (S,3) -> s = sigmoid(a), w = softmax(s) (rows).
template <class T>
void softmax_sigmoid_forward(const T* a, int S, T* s, T* w);
// dw (S,3) -> da (S,3)
template <class T>
void softmax_sigmoid_backward(const T* dw, const T* s, const T* w, int S, T* da);

// The regularisers' target sigmoid(exp(-x^2)) and its derivative.
template <class T>
T reg_target(T x);
template <class T>
T reg_target_deriv(T x);

// The regularisers on the gate outputs w (B,3) of a whole batch: the training step runs
// them between its sharded phases, so the gradient checks test what training runs. AsCoded: out = w
// - mean_b(beta (w - t(w))^2), t(x) = sigmoid(exp(-x^2)).
template <class T>
void regulariser_ascoded_forward(const T* w, int B, T beta, T* out);
template <class T>
void regulariser_ascoded_backward(const T* w, const T* dout, int B, T beta, T* dw);
// Paper (eq. 2): out = w - beta (w - t(l)), with l (B,3) the per-pixel aux losses (constant).
template <class T>
void regulariser_paper_forward(const T* w, const T* l, int B, T beta, T* out);
template <class T>
void regulariser_paper_backward(const T* dout, int B, T beta, T* dw);

}  // namespace efference::nn
