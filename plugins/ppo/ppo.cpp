// ppo: Proximal Policy Optimization (Schulman et al. 2017) with Stable-Baselines3's semantics
// (defaults, loss, logging names), written top to bottom like CleanRL's ppo_continuous_action.py:
// settings, env + policy + optimizer, resume, then per iteration: rollout -> GAE -> update -> log
// -> checkpoint.
//
// Autoreset: the VecEnv uses Gymnasium's NEXT_STEP mode. The step after an episode end is a reset
// transition (the action is ignored); it is kept out of the batch (mask `valid`). A truncated
// (time-limit) episode is bootstrapped like SB3: reward += gamma * V(final observation). The final
// observation is what the next step's forward pass sees, so its value comes for free.
//
// Resume: every `checkpoint_every` iterations the stage writes `checkpoint/` (model, optimizer,
// counters, reward normaliser, episode buffer; ctx.commit_checkpoint adds the metrics journal and
// summary) and `runner resume` continues from it. Env states cannot be saved, so a checkpoint is
// also a sync point, resumed or not: the envs are reset with seeds derived from the timestep
// count, and the action-sampling and minibatch generators are reseeded from the iteration. A
// killed and resumed run therefore equals an uninterrupted one bit for bit. Ctrl-C does not write
// an extra checkpoint (it could not be such a point): resume continues from the last one.
#include <spdlog/spdlog.h>
#include <chrono>
#include <cmath>
#include <deque>
#include <nlohmann/json.hpp>
#include <sstream>

#include "il/algorithm.h"
#include "il/checkpoint.h"
#include "il/files.h"
#include "il/nn/ppo_math.h"
#include "il/nn/torch_policy.h"
#include "il/progress.h"
#include "il/stage.h"
#include "il/vec_env.h"

namespace {

using torch::Tensor;
using json = nlohmann::json;

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct PpoArgs {
  int64_t total_timesteps = 100000;
  int64_t n_envs = 8;
  int64_t n_steps = 2048;
  int64_t batch_size = 64;
  int64_t n_epochs = 10;
  double learning_rate = 3e-4;
  std::string lr_schedule = "constant";
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip_range = 0.2;
  double clip_range_vf = 0.0;
  bool normalize_advantage = true;
  double ent_coef = 0.0;
  double vf_coef = 0.5;
  double max_grad_norm = 0.5;
  double target_kl = 0.0;
  bool normalize_reward = false;
  int64_t checkpoint_every = 10;
  int64_t env_threads = 0;
  // Measured: the MLP's small matrix products are fastest on 1 thread (2 OpenMP threads made a
  // point_mass update 30x slower on a loaded machine); the CNN gains from 2 on an idle machine.
  int64_t torch_threads = 1;
  template <class F>
  void fields(F& f) {
    f("total_timesteps", total_timesteps, "Environment steps to train for (all copies)").range(1, 1e12);
    f("n_envs", n_envs, "Environment copies (vector env)").range(1, 4096);
    f("n_steps", n_steps, "Steps per copy per rollout").range(1, 1e7);
    f("batch_size", batch_size, "Minibatch size").range(1, 1e8);
    f("n_epochs", n_epochs, "Passes over each rollout").range(1, 1000);
    f("learning_rate", learning_rate, "Adam learning rate (initial value for the linear schedule)").range(0, 1);
    f("lr_schedule", lr_schedule, "constant, or linear decay to 0 over total_timesteps")
        .choices({"constant", "linear"});
    f("gamma", gamma, "Discount factor").range(0, 1);
    f("gae_lambda", gae_lambda, "GAE lambda").range(0, 1);
    f("clip_range", clip_range, "Policy ratio clip").range(0, 10);
    f("clip_range_vf", clip_range_vf, "Value clip around the old values (0: no value clipping, SB3's None)")
        .range(0, 1e9);
    f("normalize_advantage", normalize_advantage, "Normalise advantages per minibatch");
    f("ent_coef", ent_coef, "Entropy bonus coefficient").range(-10, 10);
    f("vf_coef", vf_coef, "Value loss coefficient").range(0, 1e6);
    f("max_grad_norm", max_grad_norm, "Gradient norm clip").range(0, 1e9);
    f("target_kl", target_kl, "Stop an update's epochs when approx_kl > 1.5 target_kl (0: off, SB3's None)")
        .range(0, 100);
    f("normalize_reward", normalize_reward,
      "Scale rewards by the running std of the discounted return (VecNormalize), clip 10");
    f("checkpoint_every", checkpoint_every, "Rollout/update iterations between resumable checkpoints").range(1, 1e9);
    f("env_threads", env_threads, "Threads stepping the environments (0: the run's threads)").range(0, 1024);
    f("torch_threads", torch_threads, "libtorch intra-op threads (0: the run's threads)").range(0, 1024);
  }
};

class Ppo final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    // ---- settings ----
    const auto a = il::read_fields<PpoArgs>(ctx.params());
    const int64_t total_timesteps = a.total_timesteps, n_envs = a.n_envs, n_steps = a.n_steps;
    const int64_t batch_size = a.batch_size, n_epochs = a.n_epochs;
    const double lr0 = a.learning_rate, gamma = a.gamma, lam = a.gae_lambda;
    const double clip = a.clip_range, clip_vf = a.clip_range_vf;
    const double ent_coef = a.ent_coef, vf_coef = a.vf_coef, max_grad_norm = a.max_grad_norm;
    const double target_kl = a.target_kl;
    const bool linear_lr = a.lr_schedule == "linear", norm_adv = a.normalize_advantage;
    const bool norm_reward = a.normalize_reward;
    const int64_t checkpoint_every = a.checkpoint_every;
    auto threads_or = [&](int64_t n) { return n > 0 ? static_cast<int>(n) : ctx.threads(); };
    il::nn::configure_torch(threads_or(a.torch_threads));

    // ---- env, policy, optimizer ----
    il::EnvFactory factory = ctx.env_factory();
    auto policy = ctx.make_policy("policy", factory.observation_space(), factory.action_space());
    auto* ac = dynamic_cast<il::nn::ActorCritic*>(policy.get());
    if (!ac)
      throw il::Error("ppo: policy '" + policy->component().plugin +
                      "' is not an actor-critic (use mlp_actor_critic or cnn_actor_critic)");
    il::VecEnv envs(factory, static_cast<int>(n_envs), threads_or(a.env_threads), {ac->observation_part()});
    at::Generator shuffle_gen = at::detail::createCPUGenerator(il::mix_seed(ctx.seed(), "ppo/minibatches"));
    // SB3 ActorCriticPolicy: Adam with eps 1e-5.
    torch::optim::Adam optimizer(ac->module().parameters(), torch::optim::AdamOptions(lr0).eps(1e-5));
    il::nn::RunningMeanStd
        ret_rms;  // reward normalisation (SB3 VecNormalize: scale by the std of the discounted return)
    std::vector<double> ret(static_cast<std::size_t>(n_envs), 0.0);

    // ---- resume ----
    int64_t num_timesteps = 0, n_updates = 0, iteration = 0;
    std::deque<std::pair<double, double>> ep_info;  // last 100 episodes (reward, length), SB3's ep_info_buffer
    const auto ckpt = ctx.checkpoint_dir();
    if (std::filesystem::is_regular_file(ckpt / "state.json")) {
      // Everything read back is checked: a damaged checkpoint is an error naming the file.
      try {
        json st = json::parse(il::read_file(ckpt / "state.json"));
        num_timesteps = st.at("num_timesteps").get<int64_t>(), n_updates = st.at("n_updates").get<int64_t>();
        iteration = st.at("iteration").get<int64_t>();
        if (num_timesteps < 0 || n_updates < 0 || iteration < 0) throw il::Error("negative counters");
        for (const auto& e : st.at("ep_info")) {
          if (!e.is_array() || e.size() != 2) throw il::Error("ep_info entries must be [reward, length] pairs");
          ep_info.emplace_back(e.at(0).get<double>(), e.at(1).get<double>());
        }
        if (ep_info.size() > 100) throw il::Error("ep_info holds more than 100 episodes");
      } catch (const std::exception& e) {
        throw il::Error((ckpt / "state.json").string() + ": not a valid PPO checkpoint state: " + il::error_message(e));
      }
      policy->load(ckpt);
      // Adam keeps two moments per parameter; the return statistics are a few scalars. A file much
      // larger than that is not this run's checkpoint (and would be read whole).
      std::uintmax_t param_bytes = 0;
      for (const auto& g : optimizer.param_groups())
        for (const auto& t : g.params()) param_bytes += t.nbytes();
      for (const char* f : {"optimizer.pt", "ret_rms.pt"}) {
        try {
          const bool opt = std::string(f) == "optimizer.pt";
          // torch::load would block on a FIFO
          il::check_input_file(ckpt / f, (opt ? 3 * param_bytes : 0) + (std::uintmax_t{16} << 20));
          if (std::string(f) == "optimizer.pt")
            torch::load(optimizer, (ckpt / f).string());
          else
            torch::load(ret_rms, (ckpt / f).string());
        } catch (const std::exception& e) {
          throw il::Error((ckpt / f).string() + ": cannot load the PPO checkpoint: " + il::error_message(e));
        }
      }
      ctx.log().info("{}: resumed from {} at {} timesteps", ctx.name(), ckpt.string(), num_timesteps);
    }
    auto save_checkpoint = [&] {
      il::AtomicFile out(ckpt);
      std::filesystem::create_directories(out.temp_path());
      policy->save(out.temp_path());
      // In memory first: libtorch's file writer aborts the process on a full disk (see TorchPolicy::save).
      for (const char* f : {"optimizer.pt", "ret_rms.pt"}) {
        std::ostringstream bytes;
        if (std::string(f) == "optimizer.pt")
          torch::save(optimizer, bytes);
        else
          torch::save(ret_rms, bytes);
        il::write_file_atomic(out.temp_path() / f, bytes.str());
      }
      json e = json::array();
      for (auto [r, l] : ep_info) e.push_back({r, l});
      il::write_file_atomic(
          out.temp_path() / "state.json",
          json{{"num_timesteps", num_timesteps}, {"n_updates", n_updates}, {"iteration", iteration}, {"ep_info", e}}
                  .dump() +
              "\n");
      ctx.commit_checkpoint(out);
    };
    // The sync point at the start of every checkpoint interval (see the top of the file).
    auto sync = [&] {
      envs.reset(il::mix_seed(ctx.seed(), "ppo/envs/" + std::to_string(num_timesteps)));
      policy->seed(il::mix_seed(ctx.seed(), "ppo/actions/" + std::to_string(iteration)));
      shuffle_gen.set_current_seed(il::mix_seed(ctx.seed(), "ppo/minibatches/" + std::to_string(iteration)));
      std::fill(ret.begin(), ret.end(), 0.0);
    };

    // ---- rollout buffer [n_steps, n_envs, ...] ----
    const auto& box = ac->observation_box();
    std::vector<int64_t> obs_shape{n_steps, n_envs};
    obs_shape.insert(obs_shape.end(), box.shape.begin(), box.shape.end());
    const int64_t act_dim = ac->action_space().box.numel();
    Tensor obs_buf = torch::empty(obs_shape, box.dtype == il::DType::UInt8 ? torch::kUInt8 : torch::kFloat32);
    Tensor act_buf = torch::zeros({n_steps, n_envs, act_dim}), logp_buf = torch::zeros({n_steps, n_envs});
    Tensor val_buf = torch::zeros({n_steps, n_envs}), rew_buf = torch::zeros({n_steps, n_envs});
    Tensor done_buf = torch::zeros({n_steps, n_envs}), valid_buf = torch::zeros({n_steps, n_envs}, torch::kBool);
    std::vector<float> env_actions(static_cast<std::size_t>(n_envs * act_dim));

    const int64_t start_timesteps = num_timesteps;
    const auto t_start = std::chrono::steady_clock::now();
    il::Progress progress(ctx.name(), total_timesteps);
    progress.update(num_timesteps);
    bool first = true;  // a checkpoint from an older build may lie between sync points

    while (num_timesteps < total_timesteps && !il::StageContext::stop_requested()) {
      if (first || iteration % checkpoint_every == 0) sync();
      first = false;
      // ---- rollout: n_steps on every copy ----
      ac->module().eval();
      auto t_rollout = std::chrono::steady_clock::now();
      std::vector<uint8_t> truncated_prev(static_cast<std::size_t>(n_envs), 0);
      {
        torch::NoGradGuard ng;
        auto rew_all = rew_buf.accessor<float, 2>(), done_all = done_buf.accessor<float, 2>();
        auto valid_all = valid_buf.accessor<bool, 2>();
        for (int64_t t = 0; t < n_steps; ++t) {
          Tensor obs_t = obs_buf[t];
          obs_t.copy_(il::nn::part_tensor(envs.observations(), ac->observation_part()));
          auto out = ac->forward(obs_t);
          // Time-limit bootstrap of the previous step: obs_t is that episode's final observation.
          for (int64_t i = 0; i < n_envs; ++i)
            if (truncated_prev[i]) rew_all[t - 1][i] += static_cast<float>(gamma * out.value[i].item<double>());
          auto dist = ac->distribution(out);
          Tensor a = dist.sample(ac->generator());
          act_buf[t].copy_(a);
          logp_buf[t].copy_(dist.log_prob(a));
          val_buf[t].copy_(out.value);
          // SB3 clips the sampled action to the Box for the env but stores the unclipped one.
          il::nn::copy_actions(torch::max(torch::min(a, ac->action_high()), ac->action_low()), env_actions);
          envs.step(env_actions);
          num_timesteps += n_envs;
          auto rew = rew_all[t];
          auto done = done_all[t];
          auto valid = valid_all[t];
          for (int64_t i = 0; i < n_envs; ++i) {
            valid[i] = !envs.was_reset(static_cast<int>(i));
            bool term = envs.terminated(static_cast<int>(i)), trunc = envs.truncated(static_cast<int>(i));
            double r = envs.rewards()[i];
            if (norm_reward && valid[i]) {
              ret[i] = ret[i] * gamma + r;
              ret_rms->update(torch::full({1}, ret[i], torch::kFloat64));
              r = std::clamp(r / std::sqrt(ret_rms->var.item<double>() + 1e-8), -10.0, 10.0);
              if (term || trunc) ret[i] = 0;
            }
            rew[i] = static_cast<float>(r);
            done[i] = (term || trunc) ? 1.0f : 0.0f;
            truncated_prev[i] = trunc && !term;
          }
          for (const auto& e : envs.take_finished()) {
            ep_info.emplace_back(e.reward, static_cast<double>(e.length));
            if (ep_info.size() > 100) ep_info.pop_front();
          }
        }
      }
      // Value of the observation after the last step (bootstrap of unfinished episodes and of a
      // time limit hit at the last step).
      Tensor last_values;
      {
        torch::NoGradGuard ng;
        last_values = ac->forward(il::nn::part_tensor(envs.observations(), ac->observation_part())).value;
        for (int64_t i = 0; i < n_envs; ++i)
          if (truncated_prev[i]) rew_buf[n_steps - 1][i] += static_cast<float>(gamma * last_values[i].item<double>());
      }
      double rollout_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_rollout).count();

      // ---- GAE(lambda), backwards per copy; reset transitions are skipped ----
      Tensor adv_buf = il::nn::compute_gae(rew_buf, val_buf, done_buf, valid_buf, last_values, gamma, lam);
      Tensor ret_buf = adv_buf + val_buf;

      // ---- flatten the valid transitions ----
      Tensor idx = valid_buf.flatten().nonzero().squeeze(1);
      std::vector<int64_t> flat_obs_shape{n_steps * n_envs};
      flat_obs_shape.insert(flat_obs_shape.end(), box.shape.begin(), box.shape.end());
      Tensor b_obs = obs_buf.view(flat_obs_shape).index_select(0, idx);
      Tensor b_act = act_buf.view({-1, act_dim}).index_select(0, idx), b_logp = logp_buf.flatten().index_select(0, idx);
      Tensor b_adv = adv_buf.flatten().index_select(0, idx), b_ret = ret_buf.flatten().index_select(0, idx);
      Tensor b_val = val_buf.flatten().index_select(0, idx);
      const int64_t n_batch = idx.size(0);

      // ---- update (SB3 PPO.train) ----
      auto t_train = std::chrono::steady_clock::now();
      ac->module().train();
      double progress_remaining = 1.0 - static_cast<double>(num_timesteps) / static_cast<double>(total_timesteps);
      double lr = linear_lr ? lr0 * std::max(progress_remaining, 0.0) : lr0;
      for (auto& g : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
      std::vector<double> pg_losses, value_losses, entropy_losses, clip_fractions, approx_kls;
      double last_loss = 0;
      bool continue_training = true;
      const il::nn::PpoLossOptions loss_opts{clip, clip_vf, ent_coef, vf_coef, norm_adv};
      for (int64_t epoch = 0; epoch < n_epochs && continue_training; ++epoch) {
        Tensor perm = torch::randperm(n_batch, shuffle_gen, torch::kLong);
        for (int64_t start = 0; start < n_batch; start += batch_size) {
          Tensor mb = perm.slice(0, start, std::min(start + batch_size, n_batch));
          auto [values, logp, entropy] = ac->evaluate_actions(b_obs.index_select(0, mb), b_act.index_select(0, mb));
          il::nn::PpoLoss l =
              il::nn::ppo_loss(logp, b_logp.index_select(0, mb), b_adv.index_select(0, mb), values,
                               b_val.index_select(0, mb), b_ret.index_select(0, mb), entropy, loss_opts);
          double approx_kl = l.approx_kl;
          clip_fractions.push_back(l.clip_fraction);
          pg_losses.push_back(l.pg_loss.item<double>());
          value_losses.push_back(l.value_loss.item<double>());
          entropy_losses.push_back(l.entropy_loss.item<double>());
          approx_kls.push_back(approx_kl);
          // SB3 stops before the step that would exceed 1.5 * target_kl.
          if (target_kl > 0 && approx_kl > 1.5 * target_kl) {
            continue_training = false;
            ctx.log().debug("{}: early stop at epoch {} (approx_kl {:.4f})", ctx.name(), epoch, approx_kl);
            break;
          }
          optimizer.zero_grad();
          l.loss.backward();
          torch::nn::utils::clip_grad_norm_(ac->module().parameters(), max_grad_norm);
          optimizer.step();
          last_loss = l.loss.item<double>();
        }
        ++n_updates;
      }
      if (auto* rms = ac->obs_normalizer()) rms->update(b_obs);  // used from the next rollout on (see ActorCritic)
      double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_train).count();
      ++iteration;

      // ---- log (SB3 names) ----
      auto mean = [](const std::vector<double>& v) {
        double s = 0;
        for (double x : v) s += x;
        return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
      };
      double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      il::MetricList m = {{"train/std", torch::exp(ac->forward(b_obs.slice(0, 0, 1)).log_std).mean().item<double>()},
                          {"train/value_loss", mean(value_losses)},
                          {"train/explained_variance", il::nn::explained_variance(b_val, b_ret)},
                          {"train/entropy_loss", mean(entropy_losses)},
                          {"train/policy_gradient_loss", mean(pg_losses)},
                          {"train/approx_kl", mean(approx_kls)},
                          {"train/clip_fraction", mean(clip_fractions)},
                          {"train/loss", last_loss},
                          {"train/learning_rate", lr},
                          {"train/n_updates", static_cast<double>(n_updates)},
                          {"time/fps", static_cast<double>(num_timesteps - start_timesteps) / elapsed},
                          {"time/rollout_s", rollout_s},
                          {"time/train_s", train_s},
                          {"time/iterations", static_cast<double>(iteration)}};
      if (!ep_info.empty()) {
        double r = 0, l = 0;
        for (auto [er, el] : ep_info) r += er, l += el;
        m.push_back({"rollout/ep_rew_mean", r / static_cast<double>(ep_info.size())});
        m.push_back({"rollout/ep_len_mean", l / static_cast<double>(ep_info.size())});
        ctx.summary()["ep_rew_mean"] = r / static_cast<double>(ep_info.size());
      }
      ctx.log_metrics(num_timesteps, m);
      ctx.summary()["timesteps"] = num_timesteps;
      progress.update(std::min(num_timesteps, total_timesteps));

      if (iteration % checkpoint_every == 0 && num_timesteps < total_timesteps) save_checkpoint();
    }
    progress.finish();
    if (il::StageContext::stop_requested()) {
      ctx.log().info("{}: stopped; resume continues from the last checkpoint", ctx.name());
      return;  // the runner reports the interruption
    }
    save_checkpoint();  // the end: a resume after a kill from here on only writes the policy
    ctx.summary()["fps"] = static_cast<double>(num_timesteps - start_timesteps) /
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    il::save_policy(*policy, ctx.output_path("policy"), factory.observation_space(), factory.action_space());
  }
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment to train on (default: the experiment's env)");
  s.add_component("policy", il::PluginKind::Policy, "An actor-critic policy").default_plugin("mlp_actor_critic");
  il::declare_fields<PpoArgs>(s);
}
il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new Ppo(); }
const char* const kOutputs[] = {"policy", nullptr};

}  // namespace

IL_PLUGIN(il::PluginKind::Algorithm, "PPO (SB3 semantics) for actor-critic torch policies", nullptr, describe, create,
          kOutputs)
