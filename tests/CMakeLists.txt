find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests mirror lib/ and formats/: tests/unit/<layer>/<file>_test.cpp.
set(SVR_UNIT_TESTS
  unit/core/motion_test.cpp
  unit/core/text_test.cpp
  unit/kinematics/forward_kinematics_test.cpp
  unit/kinematics/skeleton21_test.cpp
  unit/kinematics/root_frame_test.cpp
  unit/kinematics/contacts_test.cpp
  unit/kinematics/gait_clock_test.cpp
  unit/kinematics/resample_test.cpp
  unit/kinematics/low_pass_test.cpp
  unit/kinematics/augment_test.cpp
  unit/kinematics/dataset_test.cpp
  unit/kinematics/speed_dictionary_test.cpp
  unit/kinematics/velocity_design_test.cpp
  unit/kinematics/path_test.cpp
  unit/character/rig_test.cpp
  unit/character/retarget_test.cpp
  unit/character/two_bone_ik_test.cpp
  unit/character/footfix_test.cpp
  unit/character/body_mesh_test.cpp
  unit/model/autodiff_test.cpp
  unit/model/adam_test.cpp
  unit/model/batch_test.cpp
  unit/model/training_test.cpp
  unit/model/flow_test.cpp
  unit/model/latent_test.cpp
  unit/model/generation_test.cpp
  unit/model/flow_golden_test.cpp
  unit/formats/npy_test.cpp
  unit/formats/npz_test.cpp
  unit/formats/bvh_test.cpp
  unit/formats/bvh_export_test.cpp
  unit/formats/rig_file_test.cpp
  unit/formats/joint_map_test.cpp
  unit/formats/bvh_import_test.cpp
  unit/formats/motion_stream_test.cpp
  unit/formats/dataset_file_test.cpp
  unit/formats/model_file_test.cpp
  unit/formats/training_session_test.cpp
  unit/formats/speed_dictionary_file_test.cpp
  unit/formats/plan_test.cpp
  unit/formats/path_input_test.cpp
  unit/formats/gltf_test.cpp
  unit/synthesis/label_strengths_test.cpp
  unit/synthesis/synthesis_test.cpp
  unit/model/classifier_test.cpp
  unit/formats/classifier_file_test.cpp
  unit/formats/default_files_test.cpp
  unit/evaluation/quality_test.cpp
  unit/evaluation/clustering_test.cpp
  unit/evaluation/benchmark_test.cpp
  unit/evaluation/report_test.cpp)

add_executable(unit_tests ${SVR_UNIT_TESTS})
target_link_libraries(unit_tests PRIVATE svr_evaluation TinyGLTF::TinyGLTF GTest::gtest_main ZLIB::ZLIB)
target_include_directories(unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(unit_tests PRIVATE
  SVR_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  SVR_TEST_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  SVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(unit_tests DISCOVERY_TIMEOUT 60)

# End-to-end tests: the real binaries under bats.
# Files for people to look at (the three.js screenshots) go to build/test-artefacts.
find_program(BATS bats REQUIRED)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/test-artefacts)
add_test(NAME e2e COMMAND ${BATS} ${CMAKE_CURRENT_SOURCE_DIR}/e2e)
set_tests_properties(e2e PROPERTIES ENVIRONMENT
  "SVR_BIN=${PROJECT_BINARY_DIR}/bin;SVR_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data;SVR_ARTEFACTS=${PROJECT_BINARY_DIR}/test-artefacts")
