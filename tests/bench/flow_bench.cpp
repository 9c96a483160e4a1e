// flow-bench: speed and memory of FlowSMM generation and training on this machine, printed
// as a table (medians of repeated runs). Not a test: figures depend on the machine.
//   flow-bench [--quick]   --quick: shorter motions and fewer repeats
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "formats/bvh_import.h"
#include "formats/synthetic_bvh.h"
#include "model/training.h"

namespace {

using namespace svr;
using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

long peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

FlowConfig bench_config(const std::string& name) {
  FlowConfig c = preset(name);
  c.num_styles = 8;  // as for the Xia data
  c.num_contents = 6;
  return c;
}

// Seconds per frame of generating `frames` frames for `sequences` sequences at once.
double generation_seconds_per_frame(const Flow& flow, int sequences, int frames) {
  const FlowConfig& c = flow.config();
  std::mt19937_64 generator(1);
  Flow::GenerationState state;
  const ad::Matrix condition = ad::Matrix::Zero(sequences, c.condition_size());
  const std::vector<Eigen::Index> styles(static_cast<size_t>(sequences), 0);
  const auto start = Clock::now();
  for (int t = 0; t < frames; ++t) {
    const ad::Matrix z = flow.latent().sample(styles, 1.0f, generator);
    const ad::Matrix x = flow.inverse_next(z, condition, styles, state);
    if (!x.allFinite()) std::fprintf(stderr, "flow-bench: non-finite pose at frame %d\n", t);
  }
  return std::chrono::duration<double>(Clock::now() - start).count() / frames;
}

Dataset synthetic_dataset() {
  std::vector<LabelledClip> clips;
  for (int i = 0; i < 16; ++i) {
    SyntheticGait gait;
    gait.num_frames = 300;
    gait.spine_lean_degrees = 3.0 * i;
    ImportOptions options;
    options.style = "s" + std::to_string(i % 8);
    options.content = "c" + std::to_string(i % 6);
    clips.push_back({import_bvh(synthetic_gait(gait), "clip" + std::to_string(i) + ".bvh", options), false});
  }
  return build_dataset(clips, DatasetOptions{});
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  ad::keep_freed_memory();
  const int repeats = quick ? 3 : 5;
  std::printf("FlowSMM benchmark (medians of %d runs; one thread unless said)\n\n", repeats);
  for (const std::string name : {"default", "paper"}) {
    Flow flow(bench_config(name));
    std::printf("preset %s: %ld parameters\n", name.c_str(), flow.parameters().num_values());
    for (int sequences : {1, 32}) {
      std::vector<double> runs;
      for (int r = 0; r < repeats; ++r) runs.push_back(generation_seconds_per_frame(flow, sequences, 200));
      std::printf("  generation, %2d sequence(s) at once: %8.0f frames/s (%.3f ms per frame of all)\n", sequences,
                  sequences / median(runs), 1e3 * median(runs));
    }
    for (int frames : quick ? std::vector<int>{100, 1000, 10000} : std::vector<int>{100, 1000, 10000, 100000}) {
      const double per_frame = generation_seconds_per_frame(flow, 1, frames);
      std::printf("  motion of %6d frames: %.3f ms per frame, peak memory %ld MB\n", frames, 1e3 * per_frame,
                  peak_rss_kb() / 1024);
    }
  }
  const Dataset dataset = synthetic_dataset();
  // Teacher-forced steps (--rollout 0), the work that torch_bench.py's PyTorch steps do, then
  // the default steps under the model's own rollouts.
  for (const std::string name : {"default", "paper"}) {
    for (const bool own_contexts : {false, true}) {
      FlowConfig config = bench_config(name);
      config.num_styles = static_cast<int>(dataset.style_names.size());
      config.num_contents = static_cast<int>(dataset.content_names.size());
      Flow flow(config);
      TrainOptions options;
      options.threads = 2;
      if (!own_contexts) options.rollout = 0;
      Trainer trainer(flow, dataset, options);
      trainer.initialize();
      std::vector<double> runs;
      const int rows = options.batch_size * (options.window_length - config.context_frames);
      for (int r = 0; r < repeats + 2; ++r) {
        const auto start = Clock::now();
        trainer.step();
        runs.push_back(rows / std::chrono::duration<double>(Clock::now() - start).count());
      }
      std::printf("%s, preset %s, 2 threads, batch %d x %d frames: %.0f frames/s\n",
                  own_contexts ? "training with own rollouts (the default)" : "training", name.c_str(),
                  options.batch_size, options.window_length - config.context_frames, median(runs));
    }
  }
  return 0;
}
