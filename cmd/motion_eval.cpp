// motion-eval: measures of motion streams, the paper's evaluation on a dataset's test split
// (--benchmark), and the training of the style and content classifiers it uses
// (--train-classifiers). See motion-eval(1).
#include <iostream>

#include "cmd/common/cli.h"
#include "cmd/common/output.h"
#include "core/error.h"
#include "evaluation/report.h"
#include "formats/classifier_file.h"
#include "formats/dataset_file.h"

int main(int argc, char** argv) {
  using namespace svr;
  cli::Tool tool("motion-eval", "Measure motion: quality, recognition, and the paper's Table I on a test split.",
                 cli::Takes{.format = false, .seed = true, .model = true});
  std::vector<std::string> inputs;
  std::string dataset_path, classifiers_path, reference_path, json_path, speeds_option;
  bool benchmark_mode = false, train_mode = false, table = false, same_control = false, no_classifiers = false;
  BenchmarkOptions benchmark;
  ClassifierOptions training;
  CLI::App& app = tool.app;
  app.add_option("motions", inputs, "Motion streams to measure; - is standard input")->excludes(app.get_option("--input"));
  app.add_flag("--benchmark", benchmark_mode, "The paper's evaluation of the model on the test clips of --dataset");
  app.add_flag("--train-classifiers", train_mode,
               "Train the style and content classifiers on the training clips of --dataset into -o FILE");
  app.add_option("--dataset", dataset_path, "Dataset file (bvh-import --dataset)");
  app.add_option("--classifiers", classifiers_path,
                 "Classifier file; default $STYLEVR_CLASSIFIERS, else the default classifiers (none: no recognition)");
  app.add_flag("--no-classifiers", no_classifiers, "Leave recognition out")->excludes("--classifiers");
  app.add_option("--reference", reference_path, "Real motion stream: its line, bone lengths and jitter are the reference");
  app.add_flag("--same-control", same_control, "The motions are takes of one control: measure their diversity");
  app.add_option("--json", json_path, "Write the JSON report to FILE, atomically, instead of standard output");
  app.add_flag("--table", table, "Print the table on standard output (else on standard error, unless -q)");
  app.add_option("-n,--takes", benchmark.takes, "Benchmark: generated takes per test control")
      ->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--temperature", benchmark.temperature, "Benchmark: temperature of generation")
      ->capture_default_str()->check(cli::number_in(0, 10));
  cli::add_label_strength_options(app, benchmark.label_strength, "Benchmark: ");
  cli::add_latent_correlation_option(app, benchmark.latent_correlation, "Benchmark: ");
  cli::add_smoothing_option(app, benchmark.smoothing_hz, "Benchmark: ");
  cli::add_out_of_step_option(app, benchmark.out_of_step, "Benchmark: ");
  app.add_option("--sc-frames", benchmark.sc_frames, "Benchmark: frames of each style transfer measured")
      ->capture_default_str()->check(CLI::Range(2, 100000));
  app.add_option("--long-frames", benchmark.long_frames, "Benchmark: frames of each long generated trajectory")
      ->capture_default_str()->check(CLI::Range(32, 100000));
  cli::add_speeds_option(app, speeds_option);
  app.add_option("--leave-out", benchmark.leave_out, "Benchmark: test clips to leave out, by file name")
      ->delimiter(',');
  app.add_option("--sliding-height", benchmark.quality.sliding_height,
                 "Foot sliding: highest height of a foot joint in contact above its standing height, m")
      ->capture_default_str()->check(cli::number_in(0, 10));
  cli::add_contact_options(app, benchmark.quality.contacts);
  app.add_option("--classifier-steps", training.steps, "Classifier training: Adam steps")
      ->capture_default_str()->check(CLI::Range(1, 1000000))->needs("--train-classifiers");
  std::string features = "all";
  app.add_option("--classifier-features", features,
                 "Classifier training: all (poses, their velocities, the root's rates) or pose (without the "
                 "root's rates, which in generated motion are the control's)")
      ->capture_default_str()->check(CLI::IsMember({"all", "pose"}))->needs("--train-classifiers");

  return tool.run(argc, argv, [&] {
    training.root_rates = features == "all";
    if (benchmark_mode && train_mode) throw UsageError("--benchmark and --train-classifiers are two separate runs");
    if ((benchmark_mode || train_mode) && (!inputs.empty() || app.count("--input")))
      throw UsageError("--benchmark and --train-classifiers read --dataset, not motion streams");
    if ((benchmark_mode || train_mode) && (!reference_path.empty() || same_control))
      throw UsageError("--reference and --same-control are for motion streams");
    if ((benchmark_mode || train_mode) && dataset_path.empty())
      throw UsageError(std::string(train_mode ? "--train-classifiers" : "--benchmark") + " needs --dataset FILE");
    if (!benchmark_mode && app.count("--speeds")) throw UsageError("--speeds is for --benchmark");
    if (!benchmark_mode && !train_mode && !dataset_path.empty())
      throw UsageError("--dataset is for --benchmark and --train-classifiers");
    if (train_mode != (app.count("--output") > 0))
      throw UsageError(train_mode ? "--train-classifiers needs -o FILE"
                                  : "-o is the classifier file of --train-classifiers; the report goes to --json FILE");
    if (train_mode) cli::check_writable(tool.options.output);
    cli::check_writable(json_path);
    const Dataset dataset = dataset_path.empty() ? Dataset{} : dataset_file::decode(cli::read_input(dataset_path), dataset_path);
    if (train_mode) {
      cli::refuse_binary_terminal(tool.options.output);
      training.seed = tool.options.seed;
      std::vector<Classifier> classifiers;
      for (const char* target : {"style", "content"}) {
        classifiers.push_back(train_classifier(dataset, target, training));
        const auto& t = classifiers.back().training;
        tool.log(std::string(target) + " classifier: " + std::to_string(t["training_clips"].get<int>()) +
                 " training clips; per-clip accuracy " + t["training_accuracy"].dump() + " training, " +
                 t["validation_accuracy"].dump() + " validation, " + t["test_accuracy"].dump() + " test");
      }
      cli::write_output(tool.options.output, classifier_file::encode(classifiers), true);
      return;
    }
    std::vector<Classifier> classifiers;
    if (!no_classifiers) {
      std::string path;
      try {
        path = find_classifiers(classifiers_path);  // throws only when none is given or installed
      } catch (const InputError&) {
        tool.log("no classifier file found: no recognition");
      }
      if (!path.empty()) classifiers = classifier_file::decode(cli::read_input(path), path);
    }
    std::string report, text;
    if (benchmark_mode) {
      benchmark.seed = tool.options.seed;
      const LoadedModel model = tool.load_model();
      std::string speeds_path;
      const SpeedDictionary speeds = cli::load_speeds(speeds_option, &speeds_path);
      const BenchmarkResult result = run_benchmark(model, dataset, classifiers, speeds, benchmark,
                                                   [&](const std::string& m) { tool.log(m); });
      const nlohmann::ordered_json about = {
          {"model", {{"file", find_model(tool.options.model)}, {"preset", model.info.preset},
                     {"config", model_file::config_to_json(model.flow->config())},
                     {"steps", model.info.training.value("steps", nlohmann::ordered_json())},
                     {"training", model.info.training},
                     {"latent_process", model.info.latent_process.coefficients}}},
          {"dataset", dataset_path},
          {"speeds", speeds_path},
          {"options", {{"seed", benchmark.seed}, {"temperature", benchmark.temperature},
                       {"style_strength", benchmark.label_strength.style},
                       {"content_strength", content_strengths_json(benchmark.label_strength, model.info.content_names)},
                       {"latent_correlation", benchmark.latent_correlation
                                                  ? nlohmann::ordered_json(*benchmark.latent_correlation)
                                                  : nlohmann::ordered_json("model")},
                       {"smoothing_hz", benchmark.smoothing_hz},
                       {"out_of_step", benchmark.out_of_step},
                       {"takes", benchmark.takes},
                       {"sc_frames", benchmark.sc_frames}, {"long_frames", benchmark.long_frames},
                       {"leave_out", benchmark.leave_out},
                       {"sliding_height", benchmark.quality.sliding_height}}}};
      report = report_json(result, about).dump(2) + "\n";
      text = report_table(result);
    } else {
      if (inputs.empty()) inputs.push_back(tool.options.input);
      std::vector<Motion> motions;
      for (const std::string& path : inputs)
        motions.push_back(stream::decode(cli::read_input(path), path == "-" ? "stdin" : path));
      if (same_control && motions.size() < 2) throw UsageError("--same-control needs two or more motions");
      const std::optional<Motion> reference =
          reference_path.empty() ? std::nullopt
                                 : std::optional(stream::decode(cli::read_input(reference_path), reference_path));
      std::vector<std::string> names;
      for (const std::string& path : inputs) names.push_back(path == "-" ? "stdin" : path);
      const MotionReport measured = evaluate_motions(motions, names, reference ? &*reference : nullptr, classifiers,
                                                     same_control, benchmark.quality);
      report = report_json(measured).dump(2) + "\n";
      text = report_table(measured);
    }
    if (!json_path.empty()) cli::write_output(json_path, report, false);
    if (table) cli::write_output("-", text, false);
    else if (json_path.empty()) cli::write_output("-", report, false);
    if (!table && !tool.options.quiet) std::cerr << text;
  });
}
