// bvh-import: BVH motion capture -> motion stream (21 joints, 30 fps, metres), or a folder
// of BVH files -> a training dataset. See bvh-import(1).
#include "cmd/common/cli.h"
#include "cmd/common/output.h"
#include "core/error.h"
#include "formats/bvh_import.h"
#include "formats/dataset_file.h"

#include <sstream>

int main(int argc, char** argv) {
  using namespace svr;
  cli::Tool tool("bvh-import",
                 "Import a BVH file as a motion stream of the 21-joint skeleton, or a folder of "
                 "BVH files as a training dataset (--dataset).",
                 cli::Takes{.joint_map = true});
  ImportOptions import;
  DatasetOptions dataset;
  std::string folder, test_list;
  bool no_mirror = false, no_reverse = false;
  CLI::App& app = tool.app;
  app.add_option("file", tool.options.input, "BVH file; - is standard input")
      ->excludes(app.get_option("--input"));
  app.add_option("--metres-per-unit", import.metres_per_unit,
                 "Length of one BVH unit in metres; default: the joint map's")
      ->check(cli::positive_number(1e6));
  app.add_option("--fps", import.fps, "Output frame rate")->capture_default_str()->check(cli::positive_number(1000));
  app.add_option("--style", import.style, "Style label; default: from the file name");
  app.add_option("--content", import.content, "Content label; default: from the file name");
  cli::add_contact_options(app, import.clip.contacts);
  CLI::Option* dataset_flag =
      app.add_option("--dataset", folder, "Build a training dataset (NPZ) from every .bvh in FOLDER");
  auto dataset_option = [&](CLI::Option* option) { option->needs(dataset_flag)->capture_default_str(); };
  dataset_option(app.add_option("--test-list", test_list,
                                "File naming the test clips; default: FOLDER/aberman_test_files.txt "
                                "if present, else a seeded per-style split"));
  dataset_option(app.add_option("--test-fraction", dataset.test_fraction, "Test share per style, seeded split")
                     ->check(cli::number_in(0.0, 0.9)));
  dataset_option(app.add_option("--window", dataset.window, "Window length, frames")->check(CLI::Range(2, 100000)));
  dataset_option(app.add_option("--stride", dataset.stride, "Frames between window starts")->check(CLI::Range(1, 100000)));
  dataset_option(app.add_option("--min-frames", dataset.min_frames, "Drop clips shorter than this")
                     ->check(CLI::Range(2, 100000)));
  dataset_option(app.add_flag("--no-mirror", no_mirror, "No mirrored copies of training clips"));
  dataset_option(app.add_flag("--no-reverse", no_reverse, "No time-reversed copies of training clips"));
  dataset_option(
      app.add_option("--split-seed", dataset.seed, "Seed of the per-style split and of the stitching order")
          ->check(cli::seed_value()));
  dataset_option(app.add_option("--stitch", dataset.stitch_contents,
                                "Also train on each style's clips of these contents joined into longer clips "
                                "(comma-separated, e.g. run)")
                     ->delimiter(','));
  dataset_option(app.add_option("--stitch-copies", dataset.stitch_copies,
                                "Stitched clips per style and content, each in its own order")
                     ->check(CLI::Range(1, 100)));

  return tool.run(argc, argv, [&] {
    import.joint_map = tool.joint_map();
    if (folder.empty()) {
      const std::string where = tool.options.input == "-" ? "stdin" : tool.options.input;
      std::istringstream text(cli::read_input(tool.options.input));
      const Clip clip = import_bvh(read_bvh(text, where), where, import);
      Motion motion = to_motion(clip);
      tool.write_motion(motion);
      return;
    }
    if (tool.output_encoding() != stream::Encoding::npz &&
        (!tool.options.format.empty() || tool.options.output.ends_with(".json") ||
         tool.options.output.ends_with(".npy")))
      throw UsageError("a dataset is written as NPZ only, not as " +
                       (tool.options.format.empty() ? "'" + tool.options.output + "'" : tool.options.format));
    cli::refuse_binary_terminal(tool.options.output);
    dataset.mirror = !no_mirror;
    dataset.reverse = !no_reverse;
    std::string split;
    const std::vector<LabelledClip> clips = import_folder(folder, import, test_list, dataset, split);
    const Dataset built = build_dataset(clips, dataset, import.clip);
    tool.log(std::to_string(clips.size()) + " files from " + folder + ", " + split + "\n" + summarize(built));
    cli::write_output(tool.options.output, dataset_file::encode(built), true);
  });
}
