// flow-transfer: a content clip and a style clip (motion streams) -> the content clip in
// the style of the other, by the model. See flow-transfer(1).
#include "cmd/common/cli.h"
#include "cmd/common/output.h"
#include "core/error.h"
#include "synthesis/synthesis.h"

int main(int argc, char** argv) {
  using namespace svr;
  cli::Tool tool("flow-transfer", "Restyle a motion clip with the style of another clip.",
                 cli::Takes{.model = true});
  std::string style_path;
  CLI::App& app = tool.app;
  app.add_option("content", tool.options.input, "Content clip; - is standard input")
      ->excludes(app.get_option("--input"));
  app.add_option("-s,--style-clip", style_path, "Style clip (a motion stream file)")->required();
  double smoothing_hz = kDefaultSmoothingHz;
  cli::add_smoothing_option(app, smoothing_hz);

  return tool.run(argc, argv, [&] {
    const LoadedModel model = tool.load_model();
    const Motion content = tool.read_motion();
    const Motion style = stream::decode(cli::read_input(style_path), style_path);
    using stream::Field;
    stream::require(content, {Field::fps, Field::positions, Field::root, Field::style, Field::content},
                    tool.input_name());
    stream::require(style, {Field::fps, Field::positions, Field::root, Field::style, Field::content}, style_path);
    Motion motion = transfer_style(model, content, style, smoothing_hz);
    motion.metadata["flow-transfer"] = {
        {"model", find_model(tool.options.model)}, {"style_clip", style_path}, {"smoothing_hz", smoothing_hz}};
    tool.write_motion(motion);
  });
}
