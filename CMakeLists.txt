cmake_minimum_required(VERSION 3.25)
project(stylevr VERSION 0.1.0 LANGUAGES CXX)

# Layers, each a library, each depending only on the ones before it:
#   svr_core (lib/core) <- svr_kinematics (lib/kinematics) <- svr_character
#   (lib/character: rigs, retargeting, foot clean-up, the avatar's body) <- svr_model
#   (lib/model) <- svr_formats (formats/) <- svr_synthesis (lib/synthesis: the tasks over streams)
#   <- svr_evaluation (lib/evaluation: the measures of motion and the paper's table)
#   <- svr_cli (cmd/common) <- the tools (cmd/*.cpp). Beside them, svr_draco (formats/gltf_draco:
#   Draco mesh compression over svr_formats) is linked into export-gltf alone.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
option(SVR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SVR_BUILD_TESTS "Build the unit tests" ON)
# The model's matrix products are about 4 times faster with the machine's vector units.
option(SVR_NATIVE "Optimise for the building machine's processor (-march=native)" ON)

add_compile_options(-Wall -Wextra -Wshadow)
if(SVR_NATIVE)
  # With AVX-512, GCC 12 reports false positives inside its own headers: -Wmaybe-uninitialized
  # (their `__m512 __Y = __Y;`), -Warray-bounds in Eigen's vector loads, -Wrestrict in
  # libstdc++'s string concatenation (GCC bug 105329).
  add_compile_options(-march=native -Wno-maybe-uninitialized -Wno-array-bounds -Wno-restrict)
endif()
if(SVR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 2.1 REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(TinyGLTF 2.7 REQUIRED CONFIG)
find_package(draco 1.5 REQUIRED CONFIG)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

add_library(svr_core STATIC
  lib/core/conventions.cpp
  lib/core/error.cpp
  lib/core/motion.cpp
  lib/core/text.cpp)
target_include_directories(svr_core PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(svr_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)

add_library(svr_kinematics STATIC
  lib/kinematics/forward_kinematics.cpp
  lib/kinematics/skeleton21.cpp
  lib/kinematics/root_frame.cpp
  lib/kinematics/contacts.cpp
  lib/kinematics/gait_clock.cpp
  lib/kinematics/clip.cpp
  lib/kinematics/augment.cpp
  lib/kinematics/resample.cpp
  lib/kinematics/low_pass.cpp
  lib/kinematics/dataset.cpp
  lib/kinematics/speed_dictionary.cpp
  lib/kinematics/velocity_design.cpp
  lib/kinematics/path.cpp
)
target_link_libraries(svr_kinematics PUBLIC svr_core)

add_library(svr_character STATIC
  lib/character/rig.cpp
  lib/character/retarget.cpp
  lib/character/two_bone_ik.cpp
  lib/character/footfix.cpp
  lib/character/body_mesh.cpp)
target_link_libraries(svr_character PUBLIC svr_kinematics)

add_library(svr_model STATIC
  lib/model/autodiff.cpp
  lib/model/adam.cpp
  lib/model/parameters.cpp
  lib/model/config.cpp
  lib/model/actnorm.cpp
  lib/model/invertible_linear.cpp
  lib/model/linear_step.cpp
  lib/model/transformer.cpp
  lib/model/coupling.cpp
  lib/model/latent.cpp
  lib/model/flow.cpp
  lib/model/generation.cpp
  lib/model/batch.cpp
  lib/model/training.cpp
  lib/model/classifier.cpp)
target_link_libraries(svr_model PUBLIC svr_character Threads::Threads)

add_library(svr_formats STATIC
  formats/npy.cpp
  formats/npz.cpp
  formats/bvh.cpp
  formats/joint_map.cpp
  formats/bvh_import.cpp
  formats/motion_stream.cpp
  formats/dataset_file.cpp
  formats/model_file.cpp
  formats/training_session.cpp
  formats/synthetic_bvh.cpp
  formats/speed_dictionary_file.cpp
  formats/plan.cpp
  formats/path_input.cpp
  formats/rig_file.cpp
  formats/bvh_export.cpp
  formats/gltf.cpp
  formats/classifier_file.cpp
  formats/default_files.cpp)
target_include_directories(svr_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(svr_formats PRIVATE SVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(svr_formats PUBLIC svr_model TinyGLTF::TinyGLTF PRIVATE ZLIB::ZLIB)

# Draco mesh compression, for export-gltf alone. libdraco.so exports an old copy of
# tinygltf: TinyGLTF::TinyGLTF must come before draco::draco on the link line, or tinygltf's
# calls bind to that copy and loading glTF fails or crashes (formats/gltf_draco.h).
add_library(svr_draco STATIC formats/gltf_draco.cpp)
target_link_libraries(svr_draco PUBLIC svr_formats TinyGLTF::TinyGLTF draco::draco)

add_library(svr_synthesis STATIC
  lib/synthesis/label_strengths.cpp
  lib/synthesis/synthesis.cpp)
target_link_libraries(svr_synthesis PUBLIC svr_formats)

add_library(svr_evaluation STATIC
  lib/evaluation/quality.cpp
  lib/evaluation/clustering.cpp
  lib/evaluation/benchmark.cpp
  lib/evaluation/report.cpp)
target_link_libraries(svr_evaluation PUBLIC svr_synthesis)

add_library(svr_cli STATIC
  cmd/common/cli.cpp
  cmd/common/output.cpp)
target_link_libraries(svr_cli PUBLIC svr_evaluation CLI11::CLI11)
target_compile_definitions(svr_cli PUBLIC SVR_VERSION="${PROJECT_VERSION}")

set(SVR_TOOLS bvh-import flow-train flow-sample flow-transfer velocity-design traj-draw-import
  retarget footfix export-gltf export-bvh motion-eval)
foreach(tool IN LISTS SVR_TOOLS)
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} cmd/${source}.cpp)
  target_link_libraries(${tool} PRIVATE svr_cli)
  install(TARGETS ${tool} RUNTIME DESTINATION bin)
  install(FILES man/${tool}.1 DESTINATION share/man/man1)
  install(FILES completions/stylevr.bash DESTINATION share/bash-completion/completions RENAME ${tool})
endforeach()
target_link_libraries(export-gltf PRIVATE svr_draco)
# Not installed: synthetic BVH clips for the tests and for the demo without ../shared/data.
add_executable(synthetic-bvh tests/support/synthetic_bvh_main.cpp)
target_link_libraries(synthetic-bvh PRIVATE svr_formats)

# Not installed: the speed and memory benchmark of the model (see README).
add_executable(flow-bench tests/bench/flow_bench.cpp)
target_link_libraries(flow-bench PRIVATE svr_formats)

install(FILES examples/models/default.npz DESTINATION share/stylevr/models)
install(FILES examples/models/default.speeds.json DESTINATION share/stylevr/models)
install(FILES examples/models/default.classifiers.npz DESTINATION share/stylevr/models)
install(FILES man/stylevr-motion.5 DESTINATION share/man/man5)
install(FILES man/stylevr.7 DESTINATION share/man/man7)
install(FILES completions/_stylevr DESTINATION share/zsh/vendor-completions)
install(FILES completions/stylevr.fish DESTINATION share/fish/vendor_completions.d)

if(SVR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
