#include "model/encoders.h"

#include <ATen/ThreadLocalState.h>
#include <torch/csrc/jit/frontend/tracer.h>
#include <torch/torch.h>

#include <cmath>

#include "model/parallel.h"

namespace smartway::model {
namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {
nn::Conv2d conv(int64_t in, int64_t out, int64_t k, int64_t stride = 1, int64_t pad = 0) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(pad).bias(false));
}
}  // namespace

// ---- ResNet-50 --------------------------------------------------------------------------------

BottleneckImpl::BottleneckImpl(int64_t inplanes, int64_t planes, int64_t stride,
                               bool with_downsample) {
  conv1 = register_module("conv1", conv(inplanes, planes, 1));
  bn1 = register_module("bn1", nn::BatchNorm2d(planes));
  conv2 = register_module("conv2",
                          conv(planes, planes, 3, stride, 1));  // torchvision v1.5: stride here
  bn2 = register_module("bn2", nn::BatchNorm2d(planes));
  conv3 = register_module("conv3", conv(planes, planes * 4, 1));
  bn3 = register_module("bn3", nn::BatchNorm2d(planes * 4));
  if (with_downsample)
    downsample = register_module("downsample", nn::Sequential(conv(inplanes, planes * 4, 1, stride),
                                                              nn::BatchNorm2d(planes * 4)));
}

torch::Tensor BottleneckImpl::forward(const torch::Tensor& x) {
  // In-place ReLU and residual add, as torchvision: a third less activation traffic.
  auto out = bn1(conv1(x)).relu_();
  out = bn2(conv2(out)).relu_();
  out = bn3(conv3(out));
  return out.add_(downsample ? downsample->forward(x) : x).relu_();
}

ResNet50Impl::ResNet50Impl(ResNet50Options o) : options(o) {
  conv1 = register_module("conv1", conv(3, 64, 7, 2, 3));
  bn1 = register_module("bn1", nn::BatchNorm2d(64));
  int64_t inplanes = 64;
  auto layer = [&](int64_t planes, int64_t blocks, int64_t stride) {
    nn::Sequential seq;
    seq->push_back(Bottleneck(inplanes, planes, stride, stride != 1 || inplanes != planes * 4));
    inplanes = planes * 4;
    for (int64_t i = 1; i < blocks; ++i)
      seq->push_back(Bottleneck(inplanes, planes, 1, /*downsample=*/false));
    return seq;
  };
  layer1 = register_module("layer1", layer(64, 3, 1));
  layer2 = register_module("layer2", layer(128, 4, 2));
  layer3 = register_module("layer3", layer(256, 6, 2));
  layer4 = register_module("layer4", layer(512, 3, 2));
  if (options.with_fc()) fc = register_module("fc", nn::Linear(2048, 1000));
  // torchvision's initialisation (kaiming normal, fan_out), so an untrained trunk keeps its
  // activation scale instead of decaying into subnormal floats (which run ~10x slower).
  torch::NoGradGuard no_grad;
  for (auto& m : modules(/*include_self=*/false)) {
    if (auto* c = m->as<nn::Conv2d>())
      nn::init::kaiming_normal_(c->weight, 0.0, torch::kFanOut, torch::kReLU);
    if (auto* b = m->as<nn::BatchNorm2d>()) {
      nn::init::ones_(b->weight);
      nn::init::zeros_(b->bias);
    }
  }
}

torch::Tensor ResNet50Impl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(1) == 3, "ResNet50 expects [N, 3, H, W], got ", x.sizes());
  auto h = F::max_pool2d(bn1(conv1(x)).relu_(), F::MaxPool2dFuncOptions(3).stride(2).padding(1));
  h = layer4->forward(layer3->forward(layer2->forward(layer1->forward(h))));
  if (!options.with_fc()) return h;
  return fc(torch::flatten(F::adaptive_avg_pool2d(h, F::AdaptiveAvgPool2dFuncOptions(1)), 1));
}

torch::Tensor ResNet50Impl::preprocess(const torch::Tensor& rgb_u8) {
  TORCH_CHECK(rgb_u8.dim() == 4 && rgb_u8.size(3) == 3, "expected uint8 RGB [N, H, W, 3], got ",
              rgb_u8.sizes());
  const auto mean = torch::tensor({0.485f, 0.456f, 0.406f}).view({1, 3, 1, 1});
  const auto std = torch::tensor({0.229f, 0.224f, 0.225f}).view({1, 3, 1, 1});
  return (rgb_u8.permute({0, 3, 1, 2}).to(torch::kFloat) / 255.0 - mean) / std;
}

// ---- DINOv2 -----------------------------------------------------------------------------------

torch::Tensor layerNormInFloat(nn::LayerNorm& norm, const torch::Tensor& x) {
  if (x.scalar_type() == torch::kFloat) return norm->forward(x);
  const auto fp32 = [](const torch::Tensor& t) { return t.to(torch::kFloat); };
  return F::layer_norm(fp32(x), F::LayerNormFuncOptions(norm->options.normalized_shape())
                                    .weight(fp32(norm->weight))
                                    .bias(fp32(norm->bias))
                                    .eps(norm->options.eps()))
      .to(x.scalar_type());
}

DinoBlockImpl::DinoBlockImpl(int64_t dim, int64_t heads, int64_t mlp_ratio) : heads_(heads) {
  norm1 = register_module("norm1", nn::LayerNorm(nn::LayerNormOptions({dim}).eps(1e-6)));
  // Names as the hub's Block: attn.qkv, attn.proj, ls1.gamma, mlp.fc1, mlp.fc2, ls2.gamma.
  auto attn = register_module("attn", std::make_shared<nn::Module>());
  qkv = attn->register_module("qkv", nn::Linear(dim, 3 * dim));
  proj = attn->register_module("proj", nn::Linear(dim, dim));
  auto ls1 = register_module("ls1", std::make_shared<nn::Module>());
  gamma1 = ls1->register_parameter("gamma", torch::ones({dim}));
  norm2 = register_module("norm2", nn::LayerNorm(nn::LayerNormOptions({dim}).eps(1e-6)));
  auto mlp = register_module("mlp", std::make_shared<nn::Module>());
  fc1 = mlp->register_module("fc1", nn::Linear(dim, dim * mlp_ratio));
  fc2 = mlp->register_module("fc2", nn::Linear(dim * mlp_ratio, dim));
  auto ls2 = register_module("ls2", std::make_shared<nn::Module>());
  gamma2 = ls2->register_parameter("gamma", torch::ones({dim}));
}

namespace {
torch::Tensor linearOf(nn::Linear& fp, const std::optional<Int8Linear>& int8,
                       const torch::Tensor& x) {
  return int8 ? (*int8)(x) : fp(x);
}

// softmax(q k^T) v for q [B, heads, N, d] (already scaled) and k, v [B, heads, keys, d]
// -> [B, N, heads * d].
// In fp32 inference, one (image, head) pair per task, over the intra-op threads (ours, issue 24):
// the pair's N x keys map goes from the first GEMM through softmax to the second while it is in
// cache, where bmm writes all 72 maps of a panorama (19.6 MB) before softmax reads them again; the
// GEMMs read q, k, v where the qkv layer left them and write the output in place, with no copies.
// Measured on an AVX2 EPYC, SmartWay int8 at one thread: median 1.68 s against 1.80 s, faster in
// 7 of 8 alternating runs. The pairs are split by model/parallel.h, since at::parallel_for ran
// them all on one thread in our sources (see there). bf16 keeps bmm (its oneDNN
// path); autograd, the plain ops; so does a TorchScript trace, which would otherwise record
// 144 mm nodes a layer, from several threads into one graph.
torch::Tensor attend(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
  const int64_t b = q.size(0), heads = q.size(1), n = q.size(2), keys = k.size(2), d = q.size(3);
  const bool grad = torch::GradMode::is_enabled() &&
                    (q.requires_grad() || k.requires_grad() || v.requires_grad());
  if (q.scalar_type() != torch::kFloat || grad || torch::jit::tracer::isTracing()) {
    auto attn = torch::softmax(torch::matmul(q, k.transpose(-2, -1)), -1);
    return torch::matmul(attn, v).transpose(1, 2).reshape({b, n, heads * d});
  }
  auto out = torch::empty({b, n, heads, d}, q.options());
  const at::ThreadLocalState state;  // OpenMP's threads do not inherit it (grad mode, dispatch)
  parallelFor(0, b * heads, [&](int64_t begin, int64_t end) {
    const at::ThreadLocalStateGuard guard(state);
    // One map and its softmax per thread, reused: the pool threads allocate nothing per pair.
    auto scores = torch::empty({n, keys}, q.options()),
         probs = torch::empty({n, keys}, q.options());
    for (int64_t i = begin; i < end; ++i) {
      const int64_t image = i / heads, head = i % heads;
      torch::mm_out(scores, q[image][head], k[image][head].t());
      at::_softmax_out(probs, scores, -1, /*half_to_float=*/false);
      auto slot = out.select(0, image).select(1, head);  // [N, d], rows heads * d apart
      torch::mm_out(slot, probs, v[image][head]);
    }
  });
  return out.view({b, n, heads * d});
}
}  // namespace

torch::Tensor DinoBlockImpl::forward(const torch::Tensor& x) { return forwardRows(x, x.size(1)); }

torch::Tensor DinoBlockImpl::forwardRows(const torch::Tensor& x, int64_t rows) {
  TORCH_CHECK(rows >= 1 && rows <= x.size(1), "DinoBlock: rows ", rows, " outside 1..", x.size(1));
  const int64_t b = x.size(0), n = x.size(1), c = x.size(2), d = c / heads_;
  auto q_k_v = linearOf(qkv, qkv_int8, layerNormInFloat(norm1, x))
                   .reshape({b, n, 3, heads_, d})
                   .permute({2, 0, 3, 1, 4});
  // Every token is a key and a value; only the first `rows` ask (their queries).
  const auto q = q_k_v[0].narrow(2, 0, rows) * (1.0 / std::sqrt(static_cast<double>(d)));
  auto y = attend(q, q_k_v[1], q_k_v[2]);
  auto h = x.narrow(1, 0, rows) + gamma1 * linearOf(proj, proj_int8, y);
  return h + gamma2 * linearOf(fc2, fc2_int8,
                               F::gelu(linearOf(fc1, fc1_int8,
                                                layerNormInFloat(norm2, h))));  // exact (erf) GELU
}

void DinoBlockImpl::quantizeInt8() {
  qkv_int8.emplace(qkv);
  proj_int8.emplace(proj);
  fc1_int8.emplace(fc1);
  fc2_int8.emplace(fc2);
}

DinoV2Impl::DinoV2Impl(DinoV2Options o) : options(o) {
  const int64_t dim = o.embed_dim();
  auto patch_embed = register_module("patch_embed", std::make_shared<nn::Module>());
  patch_proj = patch_embed->register_module(
      "proj", nn::Conv2d(nn::Conv2dOptions(3, dim, o.patch_size()).stride(o.patch_size())));
  cls_token = register_parameter("cls_token", torch::zeros({1, 1, dim}));
  pos_embed = register_parameter("pos_embed",
                                 torch::zeros({1, 1 + o.pretrain_grid() * o.pretrain_grid(), dim}));
  if (o.register_tokens() > 0)
    register_tokens =
        register_parameter("register_tokens", torch::zeros({1, o.register_tokens(), dim}));
  mask_token =
      register_parameter("mask_token", torch::zeros({1, dim}));  // in the hub weights; unused
  auto list = register_module("blocks", std::make_shared<nn::Module>());
  for (int64_t i = 0; i < o.depth(); ++i)
    blocks.push_back(
        list->register_module(std::to_string(i), DinoBlock(dim, o.heads(), o.mlp_ratio())));
  norm = register_module("norm", nn::LayerNorm(nn::LayerNormOptions({dim}).eps(1e-6)));
}

torch::Tensor DinoV2Impl::interpolatePosEmbed(int64_t h, int64_t w) const {
  const int64_t m = options.pretrain_grid(), dim = options.embed_dim();
  if (h == m && w == m) return pos_embed;
  // In float32 whatever the model dtype, as the hub does (no bf16 antialiased bicubic kernel).
  auto patch = pos_embed.index({torch::indexing::Slice(), torch::indexing::Slice(1)})
                   .to(torch::kFloat)
                   .reshape({1, m, m, dim})
                   .permute({0, 3, 1, 2});
  auto opts = F::InterpolateFuncOptions().mode(torch::kBicubic).align_corners(false);
  if (options.interpolation() == PosEmbedInterpolation::ScaleFactor) {
    // The hub passes the scale factor itself (offset 0.1), so the kernel samples with it.
    opts.scale_factor(std::vector<double>{(h + 0.1) / m, (w + 0.1) / m})
        .recompute_scale_factor(false);
  } else {
    opts.size(std::vector<int64_t>{h, w}).antialias(true);
  }
  patch = F::interpolate(patch, opts);
  TORCH_CHECK(patch.size(2) == h && patch.size(3) == w, "pos_embed interpolation gave ",
              patch.sizes());
  patch = patch.permute({0, 2, 3, 1}).reshape({1, h * w, dim}).to(pos_embed.dtype());
  return torch::cat(
      {pos_embed.index({torch::indexing::Slice(), torch::indexing::Slice(0, 1)}), patch}, 1);
}

torch::Tensor DinoV2Impl::embed(const torch::Tensor& x) {
  const int64_t p = options.patch_size();
  TORCH_CHECK(x.dim() == 4 && x.size(1) == 3 && x.size(2) % p == 0 && x.size(3) % p == 0,
              "DinoV2 expects [N, 3, H, W] with H, W multiples of ", p, ", got ", x.sizes());
  const int64_t b = x.size(0), gh = x.size(2) / p, gw = x.size(3) / p;
  auto t = patch_proj(x).flatten(2).transpose(1, 2);  // [N, patches, dim]
  t = torch::cat({cls_token.expand({b, -1, -1}), t}, 1);
  t = t + interpolatePosEmbed(gh, gw).to(t.dtype());
  if (options.register_tokens() > 0) {  // after the position add, between CLS and the patches
    using torch::indexing::Slice;
    t = torch::cat({t.index({Slice(), Slice(0, 1)}), register_tokens.expand({b, -1, -1}),
                    t.index({Slice(), Slice(1)})},
                   1);
  }
  return t;
}

torch::Tensor DinoV2Impl::tokens(const torch::Tensor& x) {
  auto t = embed(x);
  for (auto& blk : blocks) t = blk(t);
  return layerNormInFloat(norm, t);
}

// The CLS token alone leaves the last block: its other rows would feed nothing (every op after
// the last attention is per token), so they are not computed (ours, issue 24): the last block
// keeps its qkv layer and little else, the same arithmetic in fp32 and bf16. In int8 its proj, fc1
// and fc2 then quantize the CLS row by its own range instead of every token's; on the parity
// weights the CLS token stays as far from fp32 (relative 0.0462 against 0.0461 with all tokens).
torch::Tensor DinoV2Impl::forward(const torch::Tensor& x) {
  auto t = embed(x);
  for (size_t i = 0; i + 1 < blocks.size(); ++i) t = blocks[i](t);
  if (!blocks.empty()) t = blocks.back()->forwardRows(t, 1);
  return layerNormInFloat(norm, t).select(1, 0);
}

void DinoV2Impl::quantizeInt8() {
  for (auto& blk : blocks) blk->quantizeInt8();
}

// ---- DD-PPO depth encoder -------------------------------------------------------------------

GnBottleneckImpl::GnBottleneckImpl(int64_t inplanes, int64_t planes, int64_t groups, int64_t stride,
                                   bool with_downsample) {
  convs = register_module(
      "convs", nn::Sequential(conv(inplanes, planes, 1), nn::GroupNorm(groups, planes),
                              nn::ReLU(true), conv(planes, planes, 3, stride, 1),
                              nn::GroupNorm(groups, planes), nn::ReLU(true),
                              conv(planes, planes * 4, 1), nn::GroupNorm(groups, planes * 4)));
  if (with_downsample)
    downsample = register_module("downsample", nn::Sequential(conv(inplanes, planes * 4, 1, stride),
                                                              nn::GroupNorm(groups, planes * 4)));
}

torch::Tensor GnBottleneckImpl::forward(const torch::Tensor& x) {
  return convs->forward(x).add_(downsample ? downsample->forward(x) : x).relu_();
}

GnResNetImpl::GnResNetImpl(int64_t base, int64_t groups) {
  conv1 = register_module(
      "conv1", nn::Sequential(conv(1, base, 7, 2, 3), nn::GroupNorm(groups, base), nn::ReLU(true)));
  int64_t inplanes = base;
  auto layer = [&](int64_t planes, int64_t blocks, int64_t stride) {
    nn::Sequential seq;
    seq->push_back(
        GnBottleneck(inplanes, planes, groups, stride, stride != 1 || inplanes != planes * 4));
    inplanes = planes * 4;
    for (int64_t i = 1; i < blocks; ++i)
      seq->push_back(GnBottleneck(inplanes, planes, groups, 1, /*downsample=*/false));
    return seq;
  };
  layer1 = register_module("layer1", layer(base, 3, 1));
  layer2 = register_module("layer2", layer(base * 2, 4, 2));
  layer3 = register_module("layer3", layer(base * 4, 6, 2));
  layer4 = register_module("layer4", layer(base * 8, 3, 2));
  final_channels = inplanes;
}

torch::Tensor GnResNetImpl::forward(const torch::Tensor& x) {
  auto h = F::max_pool2d(conv1->forward(x), F::MaxPool2dFuncOptions(3).stride(2).padding(1));
  return layer4->forward(layer3->forward(layer2->forward(layer1->forward(h))));
}

DdppoDepthEncoderImpl::DdppoDepthEncoderImpl(DdppoDepthEncoderOptions o) : options(o) {
  backbone = register_module("backbone", GnResNet(o.base_planes(), o.groups()));
  compression = register_module(
      "compression", nn::Sequential(nn::Conv2d(nn::Conv2dOptions(backbone->final_channels,
                                                                 o.compression_channels(), 3)
                                                   .padding(1)
                                                   .bias(false)),
                                    nn::GroupNorm(1, o.compression_channels()), nn::ReLU(true)));
}

torch::Tensor DdppoDepthEncoderImpl::forward(const torch::Tensor& depth) {
  TORCH_CHECK(depth.dim() == 4 && depth.size(1) == 1,
              "DdppoDepthEncoder expects [N, 1, H, W], got ", depth.sizes());
  return compression->forward(backbone->forward(F::avg_pool2d(depth, F::AvgPool2dFuncOptions(2))));
}

void zeroInitResidualBranches(torch::nn::Module& resnet) {
  torch::NoGradGuard no_grad;
  int zeroed = 0;
  for (auto& item : resnet.named_parameters()) {
    const std::string& name = item.key();
    const auto ends_with = [&](const std::string& suffix) {
      return name.size() >= suffix.size() &&
             name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (ends_with(".bn3.weight") || ends_with(".convs.7.weight")) {
      item.value().zero_();
      ++zeroed;
    }
  }
  TORCH_CHECK(zeroed > 0, "zeroInitResidualBranches: no residual branch found in ", resnet.name());
}

}  // namespace smartway::model
