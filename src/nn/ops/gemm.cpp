#include "nn/ops/gemm.h"

#include <algorithm>
#include <string>
#include <utility>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/gemm.h"

namespace focustune::nn {

namespace {

const std::string kOp = "gemm";

[[noreturn]] void bad(const std::string& what) { fail(ErrorCode::InvalidArgument, kOp + ": " + what); }

// A row-major view of `rows` x `cols` values with row stride `ld` (0 = packed).
struct View {
  uint32_t rows, cols, ld;
  uint64_t elements() const { return uint64_t(rows - 1) * ld + cols; }  // from the first to the last
};

View make_view(uint32_t rows, uint32_t cols, uint32_t ld, const char* what) {
  if (ld == 0) ld = cols;
  if (ld < cols)
    bad(std::string(what) + " row stride " + std::to_string(ld) + " is below its row length " + std::to_string(cols));
  return {rows, cols, ld};
}

bool overlap(const gpu::BufferRange& x, const gpu::BufferRange& y) {
  return x.buffer == y.buffer && x.offset < y.offset + y.size && y.offset < x.offset + x.size;
}

// Checks the range for the view and binds it; the shader indexes first + row * ld + col in 32 bits.
// `alignment` as element_binding's (0: a storage buffer's).
ElementBinding bind(const gpu::Context& ctx, const gpu::BufferRange& r, const View& v, DType t, const char* what,
                    bool whole_quads = false, VkDeviceSize alignment = 0) {
  const size_t es = dtype_bytes(t);
  const gpu::BufferRange checked = checked_range(r, v.elements() * es, kOp, what);
  ElementBinding eb = element_binding(ctx, checked, es, kOp, what, alignment);
  checked_count(v.elements() + eb.first, kOp, what);
  // The shader declares A and B as arrays of 4-element quads: where the buffer has room, bind
  // whole quads so that the last scalar reads stay inside the array's declared length.
  const VkDeviceSize quad = 4 * es, whole = (eb.range.size + quad - 1) / quad * quad;
  if (whole_quads && eb.range.offset + whole <= r.buffer->size()) eb.range.size = whole;
  return eb;
}

// The Subgroup kernel reads A and B through texel views of quads (gpu::in_texels), bound from a
// multiple of minTexelBufferOffsetAlignment and of a quad; with quad_aligned() operands the view
// then ends on a whole quad.
VkDeviceSize texel_alignment(const gpu::Context& ctx, DType t) {
  return std::max<VkDeviceSize>(ctx.info().min_texel_buffer_offset_alignment, 4 * dtype_bytes(t));  // powers of 2
}

void check_tiling(const gpu::Context& ctx, const GemmTiling& t) {
  const auto& info = ctx.info();
  if (t.block_k == 0 || t.block_k % 4 != 0 || t.tile_m == 0 || t.tile_n == 0 || t.tile_m % 4 != 0 ||
      t.tile_n % 4 != 0 || t.block_m == 0 || t.block_n == 0 || t.block_m % t.tile_m != 0 || t.block_n % t.tile_n != 0)
    fail(ErrorCode::InvalidArgument,
         "gemm: tiling needs micro-tiles and block_k in multiples of 4 and blocks in multiples of the micro-tile");
  if (t.invocations() > info.max_workgroup_invocations || t.invocations() > info.max_workgroup_size[0] ||
      t.shared_bytes() > info.max_shared_memory)
    fail(ErrorCode::Unsupported, "gemm: tiling of " + std::to_string(t.invocations()) + " invocations and " +
                                     std::to_string(t.shared_bytes()) + " bytes of shared memory exceeds " + info.name +
                                     "'s limits");
}

void check_subgroup_tiling(const gpu::Context& ctx, const GemmArgs& a, const GemmTiling& t) {
  const uint32_t sg = ctx.info().subgroup_size;
  if (t.tile_m == 0 || t.tile_n == 0 || t.subgroups == 0 || t.tile_n % (4 * sg) != 0 ||
      (a.form == GemmForm::TN && t.tile_m % 4 != 0))
    fail(ErrorCode::InvalidArgument,
         "gemm: the subgroup kernel needs tile_n a multiple of 4 * the subgroup size (" + std::to_string(sg) +
             ") and, for TN, tile_m a multiple of 4");
  const uint64_t inv = uint64_t(sg) * t.subgroups;
  if (inv > ctx.info().max_workgroup_invocations || inv > ctx.info().max_workgroup_size[0])
    fail(ErrorCode::Unsupported, "gemm: " + std::to_string(t.subgroups) + " subgroups of " + std::to_string(sg) +
                                     " exceed " + ctx.info().name + "'s work-group limits");
}

// A's and B's views as the form stores them (stride 0: packed), unchecked: make_view() checks.
std::pair<View, View> operand_views(const GemmArgs& a) {
  const auto view = [](uint32_t rows, uint32_t cols, uint32_t ld) { return View{rows, cols, ld ? ld : cols}; };
  return {a.form == GemmForm::TN ? view(a.k, a.m, a.lda) : view(a.m, a.k, a.lda),
          a.form == GemmForm::NT ? view(a.n, a.k, a.ldb) : view(a.k, a.n, a.ldb)};
}

// The Subgroup kernel reads A and B only as whole quads along their contiguous dimension.
bool quad_aligned(const GemmArgs& a) {
  const auto [va, vb] = operand_views(a);
  const size_t ea = dtype_bytes(a.a_dtype), eb = dtype_bytes(a.b_dtype);
  return a.a.offset % (4 * ea) == 0 && a.b.offset % (4 * eb) == 0 && va.ld % 4 == 0 && vb.ld % 4 == 0 &&
         va.cols % 4 == 0 && vb.cols % 4 == 0;
}

// Whether A's and B's texel views fit the device's maxTexelBufferElements (65536 quads at the
// least, lavapipe 2^27), counting the alignment bound before the view.
bool texel_views_fit(const gpu::Context& ctx, const GemmArgs& a) {
  const auto [va, vb] = operand_views(a);
  const auto quads = [&](const View& v, DType t) {
    return (v.elements() + texel_alignment(ctx, t) / dtype_bytes(t) + 3) / 4;
  };
  const uint64_t limit = ctx.info().max_texel_buffer_elements;
  return ctx.info().uniform_texel_floats && quads(va, a.a_dtype) <= limit && quads(vb, a.b_dtype) <= limit;
}

}  // namespace

bool gemm_subgroup_applies(const gpu::Context& ctx, const GemmArgs& a) {
  const auto& info = ctx.info();
  const VkSubgroupFeatureFlags need = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_BALLOT_BIT;
  const uint32_t sg = info.subgroup_size;
  // The shader sizes its register tiles by the subgroup size, so that size must be fixed.
  const bool fixed_size = !info.subgroup_size_control || info.min_subgroup_size == info.max_subgroup_size;
  return (info.subgroup_operations & need) == need && sg >= 4 && sg <= 64 && (sg & (sg - 1)) == 0 && fixed_size &&
         quad_aligned(a) && texel_views_fit(ctx, a);
}

GemmTiling gemm_default_tiling(const gpu::Context& ctx, const GemmArgs& a) {
  const uint32_t max_inv = std::min<uint32_t>(ctx.info().max_workgroup_invocations, ctx.info().max_workgroup_size[0]);
  // Measured on lavapipe at the head's shapes (bench/bench_gemm.cpp): 16x16 micro-tiles run no
  // faster than 8x16 there but take LLVM several times as long to compile, and pipelines are
  // compiled at run time. Small products take 4x4 micro-tiles, which compile in a fraction of a
  // second and waste little on tails.
  GemmTiling t;
  const uint32_t sg = ctx.info().subgroup_size;
  const uint64_t fmas = uint64_t(a.m) * a.n * a.k;
  if (ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU && gemm_subgroup_applies(ctx, a)) {
    // On lavapipe (bench/bench_gemm_variants.cpp, head shapes) 32 columns with 8 or 16 rows per
    // lane ran 2.2x (NN) to 4x (NT) faster than the shared-memory kernel, and a 128-wide head's
    // weight gradient (128 x 128 outputs over a batch of 1024) 2x faster. Lavapipe compiles a pipeline
    // at its first dispatch, and the compile grows with the register tile: 16 rows took 13-22 s
    // per variant with a cold Mesa cache, 8 rows 3-5 s (2026-12-18). 16 rows pay only on the
    // 512-wide products (5120x512x512: NN 45.5 vs 38.8 GFLOP/s, TN 35.4 vs 29.3, NT 35.0 vs 39.4),
    // whose runs take thousands of 1.3 s steps (NT excepted, below); at the 128-wide head 8 rows
    // run as fast (NT 30.5 vs 30.6, NN 34.6 vs 33.4, TN 37.7 vs 37.0) for a quarter of the compile. The order of the
    // sums over k is the same for every tile, so the results are too.
    t.kernel = GemmKernel::Subgroup;
    // NT (every forward pass, the query's head inference among them) ran slower with 16 rows
    // even at 512 wide, so only the backward forms of the 512-wide heads take them; the query's
    // first run no longer compiles a 16-row variant (12.7 s with a cold cache, ACE's head).
    //
    // Small products take it too, at 4 rows a lane: the head's output layer (4 outputs at the
    // `fast` budget's batch 1024 and width 128, bench gemmv_*_1024x4x128 and kin) ran 2.9 (NT),
    // 3.4 (NN) and 2.0 ms (TN) a product on shared tiles against 0.55, 0.75 and 0.26 ms here
    // (2026-12-25), about 14% of a training step; 4 rows waste least on TN's 4-row output.
    t.tile_m = a.form != GemmForm::NT && fmas >= (uint64_t(1) << 28) ? 16 : fmas >= (uint64_t(1) << 22) ? 8 : 4;
    t.tile_n = 32 % (4 * sg) == 0 ? 32 : 4 * sg;
    t.subgroups = 1;
    return t;
  }
  // Under 2^22 multiply-adds (a head's output layer on a GPU, or one of 3 outputs) the product
  // costs little on any tile, while the 8 x 16 micro-tile took lavapipe 5 s to compile against
  // 0.5 s for 4 x 4.
  if (uint64_t(a.m) * a.n <= 256 * 256 || uint64_t(a.m) * a.n * a.k < (uint64_t(1) << 22)) {
    t = {16, 16, 16, 4, 4};
  } else {
    t = {32, 64, 16, 8, 16};
  }
  while (t.invocations() > max_inv && t.block_n > t.tile_n) t.block_n /= 2;
  return t;
}

void gemm(gpu::Stream& s, const GemmArgs& a, const GemmTiling* tiling) {
  gpu::Context& ctx = s.context();
  if (a.m == 0 || a.n == 0 || a.k == 0)
    bad("empty shape (M " + std::to_string(a.m) + ", N " + std::to_string(a.n) + ", K " + std::to_string(a.k) + ")");
  require_dtype(ctx, a.a_dtype, "gemm (A)");
  require_dtype(ctx, a.b_dtype, "gemm (B)");

  const bool a_km = a.form == GemmForm::TN;  // A stored [K,M]
  const bool b_nk = a.form == GemmForm::NT;  // B stored [N,K]
  const View va = a_km ? make_view(a.k, a.m, a.lda, "A") : make_view(a.m, a.k, a.lda, "A");
  const View vb = b_nk ? make_view(a.n, a.k, a.ldb, "B") : make_view(a.k, a.n, a.ldb, "B");
  const View vc = make_view(a.m, a.n, a.ldc, "C");

  const GemmTiling t = tiling ? *tiling : gemm_default_tiling(ctx, a);
  const bool subgroup = t.kernel == GemmKernel::Subgroup;
  const gpu::Work work{2.0 * a.m * a.n * a.k};  // the bias and beta terms are O(mn): left out
  if (subgroup) {
    if (!gemm_subgroup_applies(ctx, a))
      fail(ErrorCode::Unsupported, "gemm: the subgroup kernel needs ballot subgroup operations at a fixed size, "
                                   "A and B aligned to quads along their contiguous dimension, and texel views "
                                   "of them within maxTexelBufferElements");
    check_subgroup_tiling(ctx, a, t);
  } else {
    check_tiling(ctx, t);
  }

  const ElementBinding ba = bind(ctx, a.a, va, a.a_dtype, "A", true, subgroup ? texel_alignment(ctx, a.a_dtype) : 0);
  const ElementBinding bb = bind(ctx, a.b, vb, a.b_dtype, "B", true, subgroup ? texel_alignment(ctx, a.b_dtype) : 0);
  const bool has_bias = a.bias.buffer != nullptr, row_sums = a.row_sums.buffer != nullptr;
  // Without a bias, A is bound in its place (never read): every binding must be valid.
  const ElementBinding bbias =
      has_bias ? bind(ctx, a.bias, View{1, a.n, a.n}, DType::F32, "bias") : bind(ctx, a.a, va, a.a_dtype, "A", true);
  // Overlap is judged on the bytes the views span, not on the alignment padding bound before them.
  const auto span = [](const gpu::BufferRange& r, const View& v, DType t) {
    return gpu::BufferRange{r.buffer, r.offset, v.elements() * dtype_bytes(t)};
  };
  const gpu::BufferRange sc = span(a.c, vc, DType::F32);
  const gpu::BufferRange sa = span(a.a, va, a.a_dtype), sb = span(a.b, vb, a.b_dtype);
  if (overlap(sc, sa) || overlap(sc, sb) || (has_bias && overlap(sc, span(a.bias, View{1, a.n, a.n}, DType::F32))))
    bad("the output C overlaps an input range");
  // The row sums are written through C's binding (the kernels stay within 4 storage buffers), so
  // they lie in C's buffer, and C's binding is widened to span both.
  ElementBinding bc = bind(ctx, a.c, vc, DType::F32, "C");
  uint32_t sums_first = 0;
  if (row_sums) {
    if (a.row_sums.buffer != a.c.buffer)
      bad("the row sums must lie in C's buffer (they are written through its binding)");
    if (a.row_sums.offset % sizeof(float) != 0)
      bad("row sums offset " + std::to_string(a.row_sums.offset) + " is not a multiple of 4");
    const gpu::BufferRange ss = span(checked_range(a.row_sums, uint64_t(a.m) * 4, kOp, "row sums"), View{1, a.m, a.m},
                                     DType::F32);
    if (overlap(ss, sa) || overlap(ss, sb) || overlap(ss, sc)) bad("the row sums overlap A, B or C");
    const VkDeviceSize lo = std::min(sc.offset, ss.offset), hi = std::max(sc.offset + sc.size, ss.offset + ss.size);
    bc = element_binding(ctx, {a.c.buffer, lo, hi - lo}, sizeof(float), kOp, "C and the row sums");
    checked_count((hi - lo) / 4 + bc.first, kOp, "C and the row sums");
    sums_first = static_cast<uint32_t>(bc.first + (ss.offset - lo) / 4);
    bc.first += static_cast<uint32_t>((sc.offset - lo) / 4);
  }

  using Push = push_constants::GemmPush;
  const uint32_t sg = ctx.info().subgroup_size;
  const uint32_t tiles_m = static_cast<uint32_t>(ceil_div(a.m, subgroup ? sg * t.tile_m : t.block_m));
  const uint32_t tiles_n = static_cast<uint32_t>(ceil_div(a.n, subgroup ? t.tile_n : t.block_n));
  const Push push{a.m,
                  a.n,
                  a.k,
                  va.ld,
                  vb.ld,
                  vc.ld,
                  ba.first,
                  bb.first,
                  bc.first,
                  bbias.first,
                  a.relu ? 1u : 0u,
                  has_bias ? 1u : 0u,
                  a.accumulate ? 1u : 0u,
                  tiles_m,
                  tiles_n,
                  row_sums ? 1u : 0u,
                  sums_first};

  // Quads of a view stay inside one row when its base, stride and row length are multiples of 4.
  const auto quads = [](const ElementBinding& e, const View& v) {
    return e.first % 4 == 0 && v.ld % 4 == 0 && v.cols % 4 == 0;
  };
  const uint32_t vec = (quads(ba, va) ? 1u : 0u) | (quads(bb, vb) ? 2u : 0u);
  const gpu::Arg c_arg = a.accumulate ? gpu::inout(bc.range) : gpu::out(bc.range);
  if (subgroup) {
    if (ba.first % 4 != 0 || bb.first % 4 != 0)
      fail(ErrorCode::Unsupported, "gemm: the subgroup kernel needs A and B bound at whole quads on " +
                                       ctx.info().name);
    // C a quad at a time where its base, stride and row length allow (the view then spans whole
    // quads), and the row sums' base and count too.
    const bool c4 = bc.first % 4 == 0 && vc.ld % 4 == 0 && vc.cols % 4 == 0 &&
                    (!row_sums || (sums_first % 4 == 0 && a.m % 4 == 0));
    const gpu::PipelineDesc desc{c4 ? "gemm_sg_c4" : "gemm_sg",
                                 {sg * t.subgroups, 1, 1},
                                 {sg, t.tile_m, t.tile_n, static_cast<uint32_t>(a.form), t.subgroups,
                                  t.share_b ? 1u : 0u},
                                 0,
                                 4,
                                 sizeof(Push)};
    const gpu::Pipeline& p = ctx.pipeline(desc);
    s.dispatch(p,
               {gpu::in_texels(ba.range, texel_format(a.a_dtype, true)),
                gpu::in_texels(bb.range, texel_format(a.b_dtype, true)), gpu::in(bbias.range), c_arg},
               push, gpu::fold_groups(ceil_div(uint64_t(tiles_m) * tiles_n, t.subgroups), ctx), work);
    return;
  }
  const gpu::PipelineDesc desc{
      std::string("gemm_") + dtype_suffix(a.a_dtype) + "_" + dtype_suffix(a.b_dtype),
      {t.invocations(), 1, 1},
      {t.block_m, t.block_n, t.block_k, t.tile_m, t.tile_n, static_cast<uint32_t>(a.form), vec},
      t.shared_bytes(),
      4,
      sizeof(Push)};
  const gpu::Pipeline& p = ctx.pipeline(desc);
  s.dispatch(p, {gpu::in(ba.range), gpu::in(bb.range), gpu::in(bbias.range), c_arg}, push,
             gpu::fold_groups(uint64_t(tiles_m) * tiles_n, ctx), work);
}

}  // namespace focustune::nn
