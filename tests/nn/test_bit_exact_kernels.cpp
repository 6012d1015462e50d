// The torch fast paths that must keep torch's bits: il::nn::PackedLinear (packed where verified,
// torch's own elsewhere, re-packing after the weight changes, torch's path whenever autograd is on)
// and il::nn::FusedAdam against torch::optim::Adam.
#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "il/nn/fused_adam.h"
#include "il/nn/packed_linear.h"

namespace {

bool same_bits(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.sizes() != b.sizes()) return false;
  const auto ac = a.contiguous(), bc = b.contiguous();
  return std::memcmp(ac.data_ptr<float>(), bc.data_ptr<float>(), size_t(ac.numel()) * sizeof(float)) == 0;
}

struct Threads {  // restores the intra-op thread count
  int before = at::get_num_threads();
  explicit Threads(int n) { at::set_num_threads(n); }
  ~Threads() { at::set_num_threads(before); }
};

// The shapes of the `cnn` policy's layers at rollout batches, and odd ones (a partial panel, a
// remainder block between Q and 2Q, one row).
struct Shape {
  int64_t batch, in, out;
  bool bias;
};
const Shape kShapes[] = {{8, 4096, 256, true}, {5, 4096, 256, true},  {1, 4096, 256, true},  {8, 256, 3, true},
                         {3, 500, 40, false},  {16, 4096, 256, true}, {64, 4096, 256, true}, {8, 900, 17, true}};

TEST(PackedLinear, GivesTorchsBitsOnEveryPath) {
  torch::manual_seed(3);
  int packed_used = 0;
  for (int threads : {1, 2}) {
    Threads t(threads);
    for (const Shape& s : kShapes) {
      torch::nn::Linear layer(torch::nn::LinearOptions(s.in, s.out).bias(s.bias));
      il::nn::PackedLinear fast;
      torch::NoGradGuard no_grad;
      for (int rep = 0; rep < 3; ++rep) {
        const auto x = torch::randn({s.batch, s.in}) * (rep + 1);
        EXPECT_TRUE(same_bits(fast(*layer, x), layer->forward(x)))
            << s.batch << "x" << s.in << " -> " << s.out << ", " << threads << " thread(s)";
      }
      packed_used += il::nn::PackedLinear::verified(s.batch, s.in, s.out, s.bias);
    }
  }
  // Where the runner's OpenBLAS kernels are in use, the study's rollout shape is one the packed
  // kernel reproduces (measured: batch 8 with 2 threads); elsewhere it may fall back everywhere.
  const char* core = std::getenv("OPENBLAS_CORETYPE");
  if (!il::nn::PackedLinear::kernels().empty() && core && std::strcmp(core, "Haswell") == 0) {
    Threads t(2);
    EXPECT_TRUE(il::nn::PackedLinear::verified(8, 4096, 256, true));
    EXPECT_GT(packed_used, 0);
  }
}

TEST(PackedLinear, EveryKernelAgreesWithTheChosenOne) {
  // The AVX2 and AVX-512 kernels do the same sums: where one matches torch, so does the other.
  Threads t(2);
  const auto ks = il::nn::PackedLinear::kernels();
  if (ks.size() < 2) GTEST_SKIP() << "one kernel on this CPU";
  for (const Shape& s : kShapes)
    EXPECT_EQ(il::nn::PackedLinear::matches_torch(ks[0], s.batch, s.in, s.out, s.bias),
              il::nn::PackedLinear::matches_torch(ks[1], s.batch, s.in, s.out, s.bias))
        << s.batch << "x" << s.in << " -> " << s.out;
}

TEST(PackedLinear, RepacksAfterTheWeightChanges) {
  Threads t(2);
  torch::manual_seed(4);
  torch::nn::Linear layer(4096, 256);
  il::nn::PackedLinear fast;
  torch::NoGradGuard no_grad;
  const auto x = torch::randn({8, 4096});
  EXPECT_TRUE(same_bits(fast(*layer, x), layer->forward(x)));
  layer->weight.mul_(0.5).add_(0.01);  // in place, as an optimiser step: same storage, new version
  EXPECT_TRUE(same_bits(fast(*layer, x), layer->forward(x)));
  layer->weight.set_data(torch::randn({256, 4096}));  // new storage, as a checkpoint load
  EXPECT_TRUE(same_bits(fast(*layer, x), layer->forward(x)));
}

TEST(PackedLinear, AutogradTakesTorchsPath) {
  torch::nn::Linear layer(64, 16);
  il::nn::PackedLinear fast;
  const auto y = fast(*layer, torch::randn({8, 64}));
  ASSERT_TRUE(y.requires_grad());
  y.sum().backward();
  EXPECT_TRUE(layer->weight.grad().defined());
}

}  // namespace

namespace {

// il::nn::FusedAdam against torch::optim::Adam: the same parameters after training steps of the
// `cnn` policy's shapes (channels_last conv weights, a 1 M-weight linear layer, a 3-element bias).
TEST(FusedAdam, GivesTorchsAdamBits) {
  Threads t(2);
  auto make = [] {
    torch::manual_seed(11);
    torch::nn::Sequential net(torch::nn::Conv2d(torch::nn::Conv2dOptions(3, 32, 8).stride(4)), torch::nn::ReLU(),
                              torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 64, 4).stride(2)), torch::nn::ReLU(),
                              torch::nn::Flatten(), torch::nn::Linear(64 * 10 * 10, 256), torch::nn::ReLU(),
                              torch::nn::Linear(256, 3), torch::nn::Tanh());
    torch::NoGradGuard ng;
    for (auto& p : net->parameters())
      if (p.dim() == 4) p.set_data(p.contiguous(at::MemoryFormat::ChannelsLast));
    return net;
  };
  auto a = make(), b = make();
  torch::optim::Adam ref(a->parameters(), torch::optim::AdamOptions(3e-4));
  il::nn::FusedAdam fused(b->parameters(), 3e-4);
  EXPECT_GT(fused.fused_parameters(), 0);
  torch::manual_seed(12);
  for (int step = 0; step < 4; ++step) {
    const auto x = torch::rand({16, 3, 96, 96}).contiguous(at::MemoryFormat::ChannelsLast);
    const auto y = torch::rand({16, 3}) * 2 - 1;
    ref.zero_grad();
    torch::mse_loss(a->forward(x), y).backward();
    ref.step();
    fused.zero_grad();
    torch::mse_loss(b->forward(x), y).backward();
    fused.step();
  }
  const auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(same_bits(pa[i], pb[i])) << "parameter " << i;
}

}  // namespace
