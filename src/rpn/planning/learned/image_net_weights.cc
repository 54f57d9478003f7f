#include <fmt/format.h>

#include <algorithm>
#include <cstring>

#include "rpn/base/check.h"
#include "rpn/planning/learned/image_net.h"

// Reading a checkpoint's weights into the image evaluator's tables (ImageFastWeights); the
// evaluator itself is image_net.cc.

namespace rpn::planning::learned {

namespace {

constexpr int kMaxSymbolCombos = 59049;  // 3^10: largest tabulated focus combination set

const models::NamedWeights* find(const WeightMap& w, const std::string& name) {
  auto it = w.find(name);
  return it == w.end() ? nullptr : it->second;
}

Result<ConvLayer> read_conv(const WeightMap& w, const std::string& prefix, int cin, int cout) {
  const auto* W = find(w, prefix + ".weight");
  const auto* B = find(w, prefix + ".bias");
  if (W == nullptr || B == nullptr) {
    return Error{fmt::format("checkpoint: '{}.weight' or '.bias' is missing", prefix)};
  }
  if (W->shape != std::vector<int64_t>{cout, cin, 3, 3} || B->shape != std::vector<int64_t>{cout}) {
    return Error{
        fmt::format("checkpoint: '{}' is not a {} -> {} 3x3 convolution", prefix, cin, cout)};
  }
  // (Cout x Cin x 3 x 3) -> (9 Cin x Cout), row (ky*3 + kx)*Cin + ci.
  ConvLayer l;
  l.cin = cin;
  l.cout = cout;
  l.wt.resize(static_cast<size_t>(9) * cin * cout);
  for (int co = 0; co < cout; ++co) {
    for (int ci = 0; ci < cin; ++ci) {
      for (int t = 0; t < 9; ++t) {
        l.wt[(static_cast<size_t>(t) * cin + ci) * cout + co] =
            W->values[(static_cast<size_t>(co) * cin + ci) * 9 + t];
      }
    }
  }
  l.bias = B->values;
  return l;
}

// The optional symbol encoder "prefix.weight" (S x sym_in) + bias: (sym_in x S) layer.
Result<DenseLayer> read_linear(const WeightMap& w, const std::string& prefix, int in, int out) {
  const auto* W = find(w, prefix + ".weight");
  const auto* B = find(w, prefix + ".bias");
  if (W == nullptr || B == nullptr) {
    return Error{fmt::format("checkpoint: '{}.weight' or '.bias' is missing", prefix)};
  }
  if (W->shape != std::vector<int64_t>{out, in} || B->shape != std::vector<int64_t>{out}) {
    return Error{fmt::format("checkpoint: '{}' is not a {} -> {} Linear", prefix, in, out)};
  }
  DenseLayer l;
  l.in = in;
  l.out = out;
  l.wt.resize(static_cast<size_t>(in) * out);
  for (int o = 0; o < out; ++o) {
    for (int j = 0; j < in; ++j) {
      l.wt[static_cast<size_t>(j) * out + o] = W->values[static_cast<size_t>(o) * in + j];
    }
  }
  l.bias = B->values;
  return l;
}

// An entity head: layer 0 of `mlp` takes [slots x D object features, symbols (S or sym_in)].
// `make_symbols(combo, sym)` writes combination `combo`'s raw symbol vector (sym_in, zeroed).
template <typename MakeSymbols>
Result<ImageEntityHead> entity_head(const WeightMap& w, const std::string& name,
                                    const std::string& encoder_name, DenseMlp mlp, int d, int slots,
                                    int sym_in, int symbol_encoder, int combos,
                                    MakeSymbols make_symbols) {
  const int sym = symbol_encoder > 0 ? symbol_encoder : sym_in;
  if (mlp.in() != slots * d + sym) {
    return Error{fmt::format("checkpoint: head '{}' takes {} inputs, expected {}", name, mlp.in(),
                             slots * d + sym)};
  }
  DenseLayer encoder;
  if (symbol_encoder > 0) {
    auto e = read_linear(w, encoder_name, sym_in, symbol_encoder);
    if (!e.ok()) return e.error();
    encoder = std::move(*e);
  }
  ImageEntityHead h;
  h.slots = slots;
  DenseLayer& l0 = mlp.layers.front();
  const int h1 = l0.out;
  // Object slots: layer-0 rows s*D + r -> (D x slots*h1), column s*h1 + o.
  h.objects.resize(static_cast<size_t>(d) * slots * h1);
  for (int s = 0; s < slots; ++s) {
    for (int r = 0; r < d; ++r) {
      std::copy_n(&l0.wt[static_cast<size_t>(s * d + r) * h1], h1,
                  &h.objects[(static_cast<size_t>(r) * slots + s) * h1]);
    }
  }
  // Symbol combinations: encoder (Linear + ReLU) then the symbol rows of layer 0, in double.
  h.symbols.resize(static_cast<size_t>(combos) * h1);
  std::vector<float> raw(static_cast<size_t>(sym_in));
  std::vector<double> enc(static_cast<size_t>(sym));
  for (int c = 0; c < combos; ++c) {
    std::fill(raw.begin(), raw.end(), 0.0f);
    make_symbols(c, raw);
    if (symbol_encoder > 0) {
      for (int o = 0; o < sym; ++o) {
        double v = encoder.bias[static_cast<size_t>(o)];
        for (int j = 0; j < sym_in; ++j) {
          v += static_cast<double>(raw[static_cast<size_t>(j)]) *
               encoder.wt[static_cast<size_t>(j) * sym + o];
        }
        enc[static_cast<size_t>(o)] = v > 0.0 ? v : 0.0;
      }
    } else {
      for (int j = 0; j < sym; ++j) enc[static_cast<size_t>(j)] = raw[static_cast<size_t>(j)];
    }
    for (int o = 0; o < h1; ++o) {
      double v = 0.0;
      for (int j = 0; j < sym; ++j) {
        v += enc[static_cast<size_t>(j)] * l0.wt[static_cast<size_t>(slots * d + j) * h1 + o];
      }
      h.symbols[static_cast<size_t>(c) * h1 + o] = static_cast<float>(v);
    }
  }
  h.mlp = std::move(mlp);
  return h;
}

Result<ImageGoalHead> goal_head_weights(const WeightMap& w, const std::string& name, int objects_in,
                                        int cells, int out) {
  auto m = read_dense_mlp(w, name, false);
  if (!m.ok()) return m.error();
  if (m->in() != objects_in + 3 * cells || m->out() != out) {
    return Error{fmt::format("checkpoint: head '{}' is {} -> {}, expected {} -> {}", name, m->in(),
                             m->out(), objects_in + 3 * cells, out)};
  }
  ImageGoalHead h;
  const DenseLayer& l0 = m->layers.front();
  std::vector<double> sum(static_cast<size_t>(l0.out), 0.0);
  for (int c = 0; c < cells; ++c) {
    const float* row = &l0.wt[static_cast<size_t>(objects_in + 3 * c + symbolic::kNull) * l0.out];
    for (int o = 0; o < l0.out; ++o) sum[static_cast<size_t>(o)] += row[o];
  }
  h.null_goal.assign(sum.begin(), sum.end());
  h.mlp = std::move(*m);
  return h;
}

int ipow(int b, int e) {
  int r = 1;
  for (int i = 0; i < e; ++i) r = r > kMaxSymbolCombos ? r : r * b;
  return r;
}

}  // namespace

bool image_net_supports(const models::ModelConfig& c) {
  return c.observation_kind() == models::ObservationKind::kImages &&
         c.num_entities == c.num_objects + c.num_objects * c.num_objects &&
         c.observation_shape.size() == 4 && c.observation_shape[1] == kImageCrop &&
         c.observation_shape[2] == kImageCrop && c.observation_shape[3] == 3 &&
         ipow(3, c.num_predicates) <= kMaxSymbolCombos;
}

Result<std::shared_ptr<const ImageFastWeights>> make_image_fast_weights(
    const models::ModelConfig& config, const std::vector<models::NamedWeights>& state_dict) {
  if (!image_net_supports(config)) {
    return Error{"the plain-C++ image evaluator supports image models with entity pairs only"};
  }
  const WeightMap w = weight_map(state_dict);
  auto fw = std::make_shared<ImageFastWeights>();
  fw->config = config;
  const int n = config.num_objects, d = config.object_features(), p = config.num_predicates;
  const int cells = config.cells(), s = config.symbol_encoder;

  // Image encoder.
  {
    auto c1 = read_conv(w, "encoder.conv1", 3, 64);
    if (!c1.ok()) return c1.error();
    auto c2 = read_conv(w, "encoder.conv2", 64, 128);
    if (!c2.ok()) return c2.error();
    auto c3 = read_conv(w, "encoder.conv3", 128, 32);
    if (!c3.ok()) return c3.error();
    auto fc = read_linear(w, "encoder.fc", 288, d);
    if (!fc.ok()) return fc.error();
    fw->conv1 = std::move(*c1);
    fw->conv2 = std::move(*c2);
    fw->conv3 = std::move(*c3);
    // fc rows: torch flattens (32 x 3 x 3) as c*9 + y*3 + x; ours is (y*3 + x)*32 + c.
    fw->fc = *fc;
    for (int c = 0; c < 32; ++c) {
      for (int t = 0; t < 9; ++t) {
        std::copy_n(&fc->wt[static_cast<size_t>(c * 9 + t) * d], d,
                    &fw->fc.wt[static_cast<size_t>(t * 32 + c) * d]);
      }
    }
  }

  // Symbol combinations of the entity heads.
  auto sat_symbols = [p](int c, std::vector<float>& sym) {
    const int pred = c / 2;
    sym[static_cast<size_t>(pred)] = static_cast<float>(c % 2);
    sym[static_cast<size_t>(p + pred)] = 1.0f;
  };
  auto dep_symbols = [p](int c, std::vector<float>& sym) {
    const int vt = c % 2, pt = (c / 2) % p, vs = (c / (2 * p)) % 2, ps = c / (4 * p);
    sym[static_cast<size_t>(ps)] = static_cast<float>(vs);
    sym[static_cast<size_t>(p + ps)] = 1.0f;
    sym[static_cast<size_t>(2 * p + pt)] = static_cast<float>(vt);
    sym[static_cast<size_t>(3 * p + pt)] = 1.0f;
  };
  auto focus_symbols = [p](int c, std::vector<float>& sym) {
    for (int q = 0; q < p; ++q, c /= 3) sym[static_cast<size_t>(3 * q + c % 3)] = 1.0f;
  };

  using K = models::ModelKind;
  const K kind = config.kind;
  if (kind == K::kRpn || kind == K::kRpOnly) {
    auto pre = goal_head_weights(w, "preimage.mlp", n * d, cells, 3 * cells);
    if (!pre.ok()) return pre.error();
    fw->preimage = std::move(*pre);
    if (config.pooled_reachable) {
      auto enc = read_dense_mlp(w, "reachable.encoder", true);
      if (!enc.ok()) return enc.error();
      auto out = read_dense_mlp(w, "reachable.output", false);
      if (!out.ok()) return out.error();
      if (out->in() != enc->out() || out->out() != 2) {
        return Error{"checkpoint: pooled reachable head has unexpected sizes"};
      }
      auto r = entity_head(w, "reachable.encoder", "reachable.symbols", std::move(*enc), d, 2,
                           3 * p, s, ipow(3, p), focus_symbols);
      if (!r.ok()) return r.error();
      fw->reachable = std::move(*r);
      fw->reachable_output = std::move(*out);
    } else {
      auto r = goal_head_weights(w, "reachable.mlp", n * d, cells, 2);
      if (!r.ok()) return r.error();
      fw->flat_reachable = std::move(*r);
    }
  }
  if (kind == K::kRpn || kind == K::kSsOnly) {
    auto sat = read_dense_mlp(w, "satisfied.mlp", false);
    if (!sat.ok()) return sat.error();
    auto dep = read_dense_mlp(w, "dependency.mlp", false);
    if (!dep.ok()) return dep.error();
    if (sat->out() != 2 || dep->out() != 2) {
      return Error{"checkpoint: satisfied / dependency heads must have 2 outputs"};
    }
    auto hs = entity_head(w, "satisfied.mlp", "satisfied.encoder", std::move(*sat), d, 2, 2 * p, s,
                          2 * p, sat_symbols);
    if (!hs.ok()) return hs.error();
    auto hd = entity_head(w, "dependency.mlp", "dependency.encoder", std::move(*dep), d, 4, 4 * p,
                          s, 4 * p * p, dep_symbols);
    if (!hd.ok()) return hd.error();
    fw->satisfied = std::move(*hs);
    fw->dependency = std::move(*hd);
  }
  if (kind == K::kSsOnly || kind == K::kE2e) {
    auto sg = goal_head_weights(w, "subgoal.mlp", n * d, cells, 3 * cells);
    if (!sg.ok()) return sg.error();
    fw->subgoal = std::move(*sg);
  }
  if (kind == K::kRpOnly) {
    auto fo = goal_head_weights(w, "focus.mlp", n * d, cells, 3 * cells);
    if (!fo.ok()) return fo.error();
    fw->focus = std::move(*fo);
  }
  return std::shared_ptr<const ImageFastWeights>(std::move(fw));
}

}  // namespace rpn::planning::learned
