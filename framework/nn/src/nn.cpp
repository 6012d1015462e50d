#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>

#include <malloc.h>

#include <cmath>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "il/error.h"
#include "il/files.h"
#include "il/nn/gaussian.h"
#include "il/nn/normalizer.h"
#include "il/nn/runtime.h"
#include "il/nn/torch_policy.h"
#include "il/stage.h"
#include "il/threadpool.h"

namespace il::nn {

// ---- runtime ----
static int g_threads = 0;
static uint64_t g_scope = ~uint64_t(0);  // the compute scope (il/threadpool.h) g_threads was set in

// glibc serves blocks above its mmap threshold (dynamic, at most 32 MB) with fresh mmaps and trims
// the heap top beyond 128 KB: every training step's activations then come back as page faults
// that the kernel zeroes (18 % of a pixel PPO run's samples were in the kernel). Keeping freed
// memory in the process: pixel PPO 262 -> 309 timesteps/s on the 2-core machine.
static void keep_freed_memory() {
  static bool done = false;
  if (done) return;
  done = true;
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // glibc's maximum on 64-bit
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
}

void configure_torch(int threads) {
  keep_freed_memory();
  threads = std::max(1, threads);
  // oneDNN (mkldnn) convolutions: ~3x the training rate of the native ones on these machines.
  at::globalContext().setUserEnabledMkldnn(true);
  if (threads != g_threads) at::set_num_threads(threads);
  g_threads = threads;
  g_scope = il::compute_scope();
}
int configured_threads() { return g_threads; }
int parallel_for_threads() {
  const int64_t n = std::max(1, at::get_num_threads());
  std::mutex mu;
  std::set<std::thread::id> ids;
  at::parallel_for(0, n, 1, [&](int64_t, int64_t) {
    std::lock_guard<std::mutex> lock(mu);
    ids.insert(std::this_thread::get_id());
  });
  return int(ids.size());
}
void configure_torch_default() {
  if (g_scope != il::compute_scope()) configure_torch(il::compute_threads());  // also when never configured
}

torch::Tensor part_tensor(const ObservationBatch& batch, int part) {
  const auto& box = batch.space().parts.at(static_cast<std::size_t>(part)).box;
  std::vector<int64_t> shape{batch.size()};
  shape.insert(shape.end(), box.shape.begin(), box.shape.end());
  auto dtype = box.dtype == DType::UInt8 ? torch::kUInt8 : torch::kFloat32;
  // from_blob does not copy; the const_cast is safe because policies never write observations.
  return torch::from_blob(const_cast<uint8_t*>(batch.part_data(part)), shape, torch::TensorOptions().dtype(dtype));
}
torch::Tensor part_tensor(const ObservationBatch& batch, const std::string& part) {
  int i = batch.index(part);
  if (i < 0) throw Error("observation batch has no part '" + part + "'");
  return part_tensor(batch, i);
}

torch::Tensor images_to_float(const torch::Tensor& nhwc_u8, bool channels_last) {
  auto x = nhwc_u8.permute({0, 3, 1, 2}).to(torch::kFloat32).div_(255.0);  // keeps channels_last strides
  return channels_last ? x.contiguous(at::MemoryFormat::ChannelsLast) : x.contiguous();
}

void to_channels_last(torch::nn::Module& m) {
  torch::NoGradGuard ng;
  for (auto& p : m.parameters())
    if (p.dim() == 4) p.set_data(p.contiguous(at::MemoryFormat::ChannelsLast));
}

static torch::Tensor bound(const Box& b, bool high) {
  auto t = torch::empty({b.numel()});
  for (int64_t i = 0; i < b.numel(); ++i) t[i] = high ? b.high_at(i) : b.low_at(i);
  return t;
}
torch::Tensor box_low(const Box& b) { return bound(b, false); }
torch::Tensor box_high(const Box& b) { return bound(b, true); }

void orthogonal_init(torch::nn::Module& layer, double gain) {
  torch::NoGradGuard ng;
  for (auto& item : layer.named_parameters(false)) {
    if (item.key() == "weight")
      torch::nn::init::orthogonal_(item.value(), gain);
    else if (item.key() == "bias")
      item.value().zero_();
  }
}

torch::nn::Sequential make_mlp(int64_t in, const std::vector<int64_t>& hidden, const std::string& activation) {
  torch::nn::Sequential s;
  for (int64_t h : hidden) {
    s->push_back(torch::nn::Linear(in, h));
    if (activation == "tanh")
      s->push_back(torch::nn::Tanh());
    else if (activation == "relu")
      s->push_back(torch::nn::ReLU());
    else
      throw Error("unknown activation '" + activation + "' (expected tanh or relu)");
    in = h;
  }
  return s;
}

// ---- Gaussian ----
static const double kLogSqrt2Pi = 0.5 * std::log(2.0 * M_PI);

torch::Tensor DiagGaussian::log_prob(const torch::Tensor& x) const {
  auto z = (x - mean) * torch::exp(-log_std);
  return (-0.5 * z * z - log_std - kLogSqrt2Pi).sum(-1);
}
torch::Tensor DiagGaussian::entropy() const { return (0.5 + kLogSqrt2Pi + log_std).sum(-1).expand({mean.size(0)}); }
torch::Tensor DiagGaussian::sample(c10::optional<at::Generator> gen) const {
  return mean + torch::exp(log_std) * at::randn(mean.sizes(), gen, mean.options());
}

// ---- RunningMeanStd ----
RunningMeanStdImpl::RunningMeanStdImpl(std::vector<int64_t> shape, double epsilon) {
  auto o = torch::TensorOptions().dtype(torch::kFloat64);
  mean = register_buffer("mean", torch::zeros(shape, o));
  var = register_buffer("var", torch::ones(shape, o));
  count = register_buffer("count", torch::full({}, epsilon, o));
}

void RunningMeanStdImpl::update(const torch::Tensor& x) {
  torch::NoGradGuard ng;
  auto xd = x.to(torch::kFloat64);
  auto batch_mean = xd.mean(0);
  auto batch_var = xd.var(0, /*unbiased=*/false);  // numpy's np.var: ddof 0
  double n = static_cast<double>(x.size(0));
  auto tot = count + n;
  auto delta = batch_mean - mean;
  auto new_mean = mean + delta * n / tot;
  auto m2 = var * count + batch_var * n + delta * delta * count * n / tot;
  mean.copy_(new_mean);
  var.copy_(m2 / tot);
  count.copy_(tot);
}

torch::Tensor RunningMeanStdImpl::normalize(const torch::Tensor& x, double clip, double eps) const {
  auto m = mean.to(x.scalar_type()), s = torch::sqrt(var + eps).to(x.scalar_type());
  return torch::clamp((x - m) / s, -clip, clip);
}

// ---- TorchPolicy ----
TorchPolicy::TorchPolicy(const CreateContext& ctx, std::string part) : part_(std::move(part)) {
  if (!ctx.observation_space || !ctx.action_space) throw Error("a torch policy needs the environment's spaces");
  obs_box_ = ctx.observation_space->at(part_).box;
  act_ = *ctx.action_space;
  if (act_.discrete) throw Error("torch policies support continuous (Box) action spaces only");
  low_ = box_low(act_.box);
  high_ = box_high(act_.box);
  gen_ = at::detail::createCPUGenerator(mix_seed(ctx.seed, "torch_policy/actions"));
  configure_torch_default();
  // The derived class builds its layers right after this constructor, drawing their initial
  // weights from libtorch's global generator: seeding it here makes them a function of ctx.seed.
  // (Policies are created on one thread; nothing else draws from the global generator.)
  torch::manual_seed(mix_seed(ctx.seed, "torch_policy/init"));
}
TorchPolicy::~TorchPolicy() = default;

torch::Tensor TorchPolicy::observation_tensor(const ObservationBatch& batch) const { return part_tensor(batch, part_); }

void TorchPolicy::seed(uint64_t seed) { gen_.set_current_seed(seed); }

void TorchPolicy::save(const std::filesystem::path& dir) const {
  torch::serialize::OutputArchive ar;
  module().save(ar);
  // Serialised in memory and written by write_file_atomic: libtorch's own file writer throws
  // from a destructor when the disk is full, which aborts the process (std::terminate).
  std::ostringstream bytes;
  ar.save_to(bytes);
  write_file_atomic(dir / "model.pt", bytes.str());
}

void TorchPolicy::load(const std::filesystem::path& dir) {
  auto path = dir / "model.pt";
  if (!entry_exists(path)) throw Error(path.string() + ": missing model weights");
  // The network was built from policy.json's parameters; the weights must fit it exactly, or the
  // policy would run with a mix of loaded and freshly initialised shapes.
  std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
  std::uintmax_t tensor_bytes = 0;
  for (const auto& p : module().named_parameters()) {
    shapes.emplace_back(p.key(), p.value().sizes().vec());
    tensor_bytes += p.value().nbytes();
  }
  for (const auto& b : module().named_buffers()) {
    shapes.emplace_back(b.key(), b.value().sizes().vec());
    tensor_bytes += b.value().nbytes();
  }
  // torch::load would block on a FIFO and read a device without end; and a file much larger than
  // the network's tensors (plus the archive's few kilobytes of records) is not its weights.
  check_input_file(path, 2 * tensor_bytes + (std::uintmax_t{16} << 20));
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(path.string());
    module().load(ar);
  } catch (const c10::Error& e) {
    throw Error(path.string() +
                ": cannot load the model (wrong architecture or corrupt file): " + e.what_without_backtrace());
  }
  std::size_t i = 0;
  auto check = [&](const std::string& name, const torch::Tensor& t) {
    if (i >= shapes.size() || shapes[i].first != name || shapes[i].second != t.sizes().vec())
      throw Error(path.string() + ": the weights do not fit the architecture in policy.json (tensor '" + name +
                  "' has shape " + c10::str(t.sizes()) + ")");
    ++i;
  };
  for (const auto& p : module().named_parameters()) check(p.key(), p.value());
  for (const auto& b : module().named_buffers()) check(b.key(), b.value());
  after_load();
}

void copy_actions(const torch::Tensor& a, std::span<float> actions) {
  auto c = a.to(torch::kFloat32).contiguous();
  if (static_cast<std::size_t>(c.numel()) != actions.size())
    throw Error("policy produced " + std::to_string(c.numel()) + " action values for a buffer of " +
                std::to_string(actions.size()));
  std::memcpy(actions.data(), c.data_ptr<float>(), actions.size() * sizeof(float));
}

// ---- ActorCritic ----
ActorCritic::~ActorCritic() = default;

std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> ActorCritic::evaluate_actions(const torch::Tensor& obs,
                                                                                      const torch::Tensor& actions) {
  auto out = forward(obs);
  auto d = distribution(out);
  return {out.value, d.log_prob(actions), d.entropy()};
}

void ActorCritic::act(const ObservationBatch& obs, std::span<float> actions, bool deterministic) {
  torch::InferenceMode im;
  auto out = forward(observation_tensor(obs));
  auto a = deterministic ? out.mean : distribution(out).sample(generator());
  copy_actions(torch::max(torch::min(a, action_high()), action_low()), actions);
}

std::string ActorCritic::torchscript_forward() const {
  std::string body = torchscript_mean();
  if (body.empty()) return {};
  return "def forward(self, obs: Tensor) -> Tensor:\n" + body +
         "    return torch.max(torch.min(mean, self.action_high), self.action_low)\n";
}

// ---- ActionRegressor ----
ActionRegressor::~ActionRegressor() = default;

void ActionRegressor::act(const ObservationBatch& obs, std::span<float> actions, bool) {
  torch::InferenceMode im;
  copy_actions(to_env(forward(observation_tensor(obs))), actions);
}

}  // namespace il::nn
