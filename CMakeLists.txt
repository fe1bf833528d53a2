cmake_minimum_required(VERSION 3.10)
project(topspin)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Every source, test and interface file is named below, one list per layer: a file left out is
# an error test_build_lists reports (no file(GLOB) to hide it). Every target and test carries
# the topspin_ prefix (no clash with another package's test_ekf in one workspace); programs
# that launch files run keep their names through OUTPUT_NAME.

set(TOPSPIN_ROS_COMPONENTS
  roscpp nodelet pluginlib std_msgs geometry_msgs sensor_msgs visualization_msgs
  tf2 tf2_ros tf2_eigen tf2_geometry_msgs rosbag dynamic_reconfigure diagnostic_updater
  message_filters cv_bridge image_transport message_generation)
find_package(catkin REQUIRED COMPONENTS ${TOPSPIN_ROS_COMPONENTS})
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED)
find_package(Ceres REQUIRED)
find_package(VISP REQUIRED COMPONENTS visp_core visp_vs visp_robot visp_visual_features)
find_package(benchmark REQUIRED)
find_package(yaml-cpp REQUIRED)

# ---- messages, services, dynamic_reconfigure ----
set(TOPSPIN_MSG_FILES
  BallObservation.msg
  BallSpin.msg
  BallState.msg
  BrandObservation.msg
  FrameTiming.msg
  PredictedTrajectory.msg
  RacketCommand.msg
  ReboundParameters.msg
  ReturnLanding.msg
  ShotTruth.msg
  TrackingStatus.msg)
set(TOPSPIN_SRV_FILES
  ComputeRebound.srv
  PlanReturn.srv
  PredictTrajectory.srv)
add_message_files(FILES ${TOPSPIN_MSG_FILES})
add_service_files(FILES ${TOPSPIN_SRV_FILES})
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs visualization_msgs)
generate_dynamic_reconfigure_options(cfg/Prediction.cfg)

# catkin_package(DEPENDS NAME) hands NAME_INCLUDE_DIRS and NAME_LIBRARIES to the packages that
# find_package(topspin). The installed headers include Eigen, OpenCV, Ceres and yaml-cpp (ViSP
# only in core's .cpp files: the shared library carries it). Ceres names only its imported
# target Ceres::ceres, unknown in a downstream package: export the library by name (catkin
# resolves it to Debian's libceres.a, the file Ceres::ceres itself names); yaml-cpp sets
# YAML_CPP_INCLUDE_DIR (singular).
set(TOPSPIN_CERES_LIBRARIES ceres)
set(YAML_CPP_INCLUDE_DIRS ${YAML_CPP_INCLUDE_DIR})
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES topspin_core topspin_ros topspin_nodelets
  CATKIN_DEPENDS roscpp nodelet message_runtime std_msgs geometry_msgs sensor_msgs
    visualization_msgs tf2_ros image_transport dynamic_reconfigure
  DEPENDS EIGEN3 OpenCV TOPSPIN_CERES YAML_CPP)

set(TOPSPIN_WARNINGS -Wall -Wextra -Werror)
# No build path in the programs: __FILE__ (ROS_INFO, assert) names files relative to the source
# tree and the devel space, so that nothing installed points into either (test_install_space).
set(TOPSPIN_PREFIX_MAPS
  -fmacro-prefix-map=${CMAKE_CURRENT_SOURCE_DIR}/=
  -fmacro-prefix-map=${CATKIN_DEVEL_PREFIX}/=)
add_compile_options(${TOPSPIN_PREFIX_MAPS})

# ---- 1. core: plain C++17, no ROS header (test_layering) ----
set(TOPSPIN_CORE_SOURCES
  src/core/audit/audit.cpp
  src/core/audit/extension.cpp
  src/core/audit/fit.cpp
  src/core/audit/hidden_effect.cpp
  src/core/audit/report.cpp
  src/core/audit/stats.cpp
  src/core/audit/trajectory_cost.cpp
  src/core/estimation/bounce_detector.cpp
  src/core/estimation/bounce_hypothesis.cpp
  src/core/estimation/cramer_rao.cpp
  src/core/estimation/ekf.cpp
  src/core/estimation/ekf_step.cpp
  src/core/estimation/estimate.cpp
  src/core/estimation/flight_dynamics.cpp
  src/core/estimation/methods.cpp
  src/core/estimation/nakashima.cpp
  src/core/estimation/nelder_mead.cpp
  src/core/estimation/plausibility.cpp
  src/core/estimation/polynomial_fit.cpp
  src/core/estimation/predictor.cpp
  src/core/estimation/rebound_learner.cpp
  src/core/estimation/spin_evidence.cpp
  src/core/estimation/trajectory_fit.cpp
  src/core/estimation/window_flow.cpp
  src/core/eval/accuracy_001.cpp
  src/core/eval/accuracy_common.cpp
  src/core/eval/filter_bounce_score.cpp
  src/core/eval/playback_score.cpp
  src/core/eval/predict_score.cpp
  src/core/eval/prediction_score.cpp
  src/core/eval/stage_profile.cpp
  src/core/io/input_flaws.cpp
  src/core/io/number_list.cpp
  src/core/io/numeric_table.cpp
  src/core/io/output_guard.cpp
  src/core/io/stamp_gate.cpp
  src/core/io/trajectory_csv.cpp
  src/core/io/wake_probe.cpp
  src/core/pantilt/joint_preview.cpp
  src/core/pantilt/pan_tilt.cpp
  src/core/pantilt/pan_tilt_layout.cpp
  src/core/pantilt/pan_tilt_servo.cpp
  src/core/pantilt/sight_line_predictor.cpp
  src/core/pantilt/tracker.cpp
  src/core/pantilt/tracker_start.cpp
  src/core/physics/event_locator.cpp
  src/core/physics/flight_law.cpp
  src/core/physics/flight_model.cpp
  src/core/physics/model.cpp
  src/core/physics/propagator.cpp
  src/core/physics/racket.cpp
  src/core/physics/rebound_law.cpp
  src/core/physics/setup.cpp
  src/core/planning/return_planner.cpp
  src/core/sim/brand_render.cpp
  src/core/sim/brand_scene.cpp
  src/core/sim/effects.cpp
  src/core/sim/live_scene.cpp
  src/core/sim/pan_tilt_rig.cpp
  src/core/sim/render.cpp
  src/core/sim/return_score.cpp
  src/core/sim/scene.cpp
  src/core/sim/start_gate.cpp
  src/core/tune/report.cpp
  src/core/tune/segment.cpp
  src/core/tune/spin_prior.cpp
  src/core/tune/tune.cpp
  src/core/vision/brand_pipeline.cpp
  src/core/vision/brand_pose.cpp
  src/core/vision/brand_recognition.cpp
  src/core/vision/brand_spin.cpp
  src/core/vision/camera.cpp
  src/core/vision/detector.cpp
  src/core/vision/stereo_pipeline.cpp
  src/core/vision/triangulation.cpp)
add_library(topspin_core ${TOPSPIN_CORE_SOURCES})
target_include_directories(topspin_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_include_directories(topspin_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${VISP_INCLUDE_DIRS})
target_link_libraries(topspin_core PUBLIC Ceres::ceres ${OpenCV_LIBRARIES} ${VISP_LIBRARIES}
  yaml-cpp)
target_compile_options(topspin_core PRIVATE ${TOPSPIN_WARNINGS})

# ---- 2. ros: converters and parameter helpers ----
set(TOPSPIN_ROS_SOURCES
  src/ros/bag_trajectories.cpp
  src/ros/camera_frames.cpp
  src/ros/converters.cpp
  src/ros/markers.cpp
  src/ros/node_params.cpp
  src/ros/pan_tilt_head_config.cpp
  src/ros/pan_tilt_heads.cpp
  src/ros/pan_tilt_tracker_params.cpp
  src/ros/param_set.cpp
  src/ros/prediction_params.cpp
  src/ros/prediction_reconfigure.cpp
  src/ros/rebound_params.cpp
  src/ros/return_planner_params.cpp
  src/ros/scorer_params.cpp
  src/ros/simulator_params.cpp
  src/ros/spin_estimation_params.cpp
  src/ros/stereo_params.cpp)
add_library(topspin_ros ${TOPSPIN_ROS_SOURCES})
target_include_directories(topspin_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(topspin_ros PUBLIC topspin_core ${catkin_LIBRARIES})
target_compile_options(topspin_ros PRIVATE ${TOPSPIN_WARNINGS})
add_dependencies(topspin_ros ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)

# ---- 3. nodelets (nodelet_plugins.xml) ----
set(TOPSPIN_NODELET_SOURCES
  src/nodelets/ball_simulator.cpp
  src/nodelets/demo_scorer.cpp
  src/nodelets/pan_tilt_tracker.cpp
  src/nodelets/rebound_model.cpp
  src/nodelets/return_planner.cpp
  src/nodelets/spin_estimation.cpp
  src/nodelets/stereo_triangulation.cpp
  src/nodelets/trajectory_prediction.cpp)
add_library(topspin_nodelets ${TOPSPIN_NODELET_SOURCES})
target_link_libraries(topspin_nodelets PUBLIC topspin_ros)
target_compile_options(topspin_nodelets PRIVATE ${TOPSPIN_WARNINGS})
add_dependencies(topspin_nodelets ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)

# ---- 4. standalone nodes: src/nodes/NAME.cpp (each a nodelet::Loader of its nodelet, but
#      camera_frames: the static camera frames of a calibration YAML on /tf_static) ----
set(TOPSPIN_NODE_SOURCES
  src/nodes/ball_simulator_node.cpp
  src/nodes/camera_frames_node.cpp
  src/nodes/pan_tilt_tracker_node.cpp
  src/nodes/rebound_model_node.cpp
  src/nodes/return_planner_node.cpp
  src/nodes/stereo_triangulation_node.cpp
  src/nodes/trajectory_prediction_node.cpp)
set(TOPSPIN_NODE_TARGETS)
foreach(src ${TOPSPIN_NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(topspin_${name} ${src})
  set_target_properties(topspin_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(topspin_${name} topspin_ros)
  target_compile_options(topspin_${name} PRIVATE ${TOPSPIN_WARNINGS})
  list(APPEND TOPSPIN_NODE_TARGETS topspin_${name})
endforeach()

# ---- 5. tools: the `topspin` command line (one file per subcommand) and `topspin_bench` ----
# Shared by both programs (static, not installed).
set(TOPSPIN_TOOL_SUPPORT_SOURCES
  src/tools/bag_input.cpp
  src/tools/cli.cpp
  src/tools/frame_offset.cpp
  src/tools/package_paths.cpp)
add_library(topspin_tool_support STATIC ${TOPSPIN_TOOL_SUPPORT_SOURCES})
target_include_directories(topspin_tool_support PUBLIC src/tools)
target_link_libraries(topspin_tool_support PUBLIC topspin_ros)
target_compile_definitions(topspin_tool_support PUBLIC TOPSPIN_WITH_ROS=1)
target_compile_options(topspin_tool_support PRIVATE ${TOPSPIN_WARNINGS})

# `topspin`: no Google Benchmark (`topspin bench` runs topspin_bench beside it).
set(TOPSPIN_CLI_SOURCES
  src/tools/main.cpp
  src/tools/cmd_bench_proxy.cpp
  src/tools/cmd_audit.cpp
  src/tools/cmd_model.cpp
  src/tools/cmd_predict.cpp
  src/tools/cmd_racket.cpp
  src/tools/cmd_simulate.cpp
  src/tools/cmd_tune.cpp)
add_executable(topspin_cli ${TOPSPIN_CLI_SOURCES})
set_target_properties(topspin_cli PROPERTIES OUTPUT_NAME topspin)
target_link_libraries(topspin_cli topspin_tool_support)
target_compile_options(topspin_cli PRIVATE ${TOPSPIN_WARNINGS})

# `topspin_bench`: the benches and accuracy harnesses.
set(TOPSPIN_BENCH_SOURCES
  src/tools/bench_main.cpp
  src/tools/bench_registry.cpp
  src/tools/bench_accuracy.cpp
  src/tools/bench_audit.cpp
  src/tools/bench_bounce.cpp
  src/tools/bench_estimation.cpp
  src/tools/bench_fit.cpp
  src/tools/bench_physics.cpp
  src/tools/bench_playback.cpp
  src/tools/bench_return.cpp
  src/tools/bench_spin.cpp
  src/tools/bench_vision.cpp)
add_executable(topspin_bench ${TOPSPIN_BENCH_SOURCES})
target_link_libraries(topspin_bench topspin_tool_support benchmark::benchmark)
target_compile_options(topspin_bench PRIVATE ${TOPSPIN_WARNINGS})
# The devel space's `topspin bench` finds topspin_bench beside it: build them together.
add_dependencies(topspin_cli topspin_bench)

# ---- install (catkin layout; test_install_space installs it and runs from there) ----
install(TARGETS topspin_core topspin_ros topspin_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS topspin_cli topspin_bench ${TOPSPIN_NODE_TARGETS}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY launch config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# Where launch files ($(find topspin)/scripts/realtime) and the CLI (package_paths.h) look.
install(PROGRAMS scripts/realtime scripts/audit_plots.py scripts/loader_guard
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/scripts)
# The two-machine launch files' python nodes (the link relay and the run's recorder, issue 19).
install(PROGRAMS scripts/link_relay scripts/two_machines_check
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- tests ----
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # gtests: target topspin_NAME for test/.../NAME.cpp, linked to LIB; TOPSPIN_TOOL is the
  # built `topspin` (with topspin_bench beside it).
  function(topspin_add_gtest src lib)
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(topspin_${name} ${src} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(topspin_${name} ${lib} ${GTEST_MAIN_LIBRARIES})
    target_compile_options(topspin_${name} PRIVATE ${TOPSPIN_WARNINGS})
    target_compile_definitions(topspin_${name} PRIVATE
      TOPSPIN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      TOPSPIN_TOOL="$<TARGET_FILE:topspin_cli>")
    add_dependencies(topspin_${name} topspin_cli topspin_bench)
  endfunction()

  # Core gtests (no ROS).
  set(TOPSPIN_CORE_GTESTS
  test/core/test_audit_cli.cpp
  test/core/test_audit_hidden.cpp
  test/core/test_audit_null.cpp
  test/core/test_audit_pairs.cpp
  test/core/test_audit_stats.cpp
  test/core/test_audit_world.cpp
  test/core/test_bench_accuracy_cli.cpp
  test/core/test_brand_covariance.cpp
  test/core/test_brand_limb.cpp
  test/core/test_brand_pose.cpp
  test/core/test_brand_recognition.cpp
  test/core/test_brand_spin.cpp
  test/core/test_brand_stagger.cpp
  test/core/test_cli.cpp
  test/core/test_cli_predict.cpp
  test/core/test_cramer_rao.cpp
  test/core/test_ekf.cpp
  test/core/test_ekf_bounce_hypothesis.cpp
  test/core/test_event_locator.cpp
  test/core/test_fit_derivatives.cpp
  test/core/test_fit_second_start.cpp
  test/core/test_flawed_rows.cpp
  test/core/test_fuzz_readers.cpp
  test/core/test_hostile_files.cpp
  test/core/test_io_csv.cpp
  test/core/test_joint_preview.cpp
  test/core/test_layering.cpp
  test/core/test_live_scene.cpp
  test/core/test_model_yaml.cpp
  test/core/test_net_probability.cpp
  test/core/test_output_guard.cpp
  test/core/test_pan_tilt_layout.cpp
  test/core/test_pan_tilt_rig.cpp
  test/core/test_pan_tilt_servo.cpp
  test/core/test_pantilt_tracker.cpp
  test/core/test_physics_flight.cpp
  test/core/test_playback_score.cpp
  test/core/test_prediction_score.cpp
  test/core/test_predictor.cpp
  test/core/test_propagator_events.cpp
  test/core/test_racket.cpp
  test/core/test_rebound.cpp
  test/core/test_rebound_gate.cpp
  test/core/test_rebound_learner.cpp
  test/core/test_return_planner.cpp
  test/core/test_return_score.cpp
  test/core/test_segment.cpp
  test/core/test_setup.cpp
  test/core/test_sim.cpp
  test/core/test_spin_covariance.cpp
  test/core/test_spin_drag.cpp
  test/core/test_spin_drag_cli.cpp
  test/core/test_spin_evidence.cpp
  test/core/test_spin_prior.cpp
  test/core/test_stage_profile.cpp
  test/core/test_stamp_gate.cpp
  test/core/test_start_gate.cpp
  test/core/test_tracker_start.cpp
  test/core/test_trajectory_estimators.cpp
  test/core/test_tune.cpp
  test/core/test_tune_cli.cpp
  test/core/test_tune_pre_bounce.cpp
  test/core/test_vision_bench_cli.cpp
  test/core/test_vision_camera.cpp
  test/core/test_vision_latency_path.cpp
  test/core/test_wake_probe.cpp
  test/core/test_vision_rendered.cpp
  test/core/test_vision_triangulation.cpp
  test/core/test_window_flow.cpp)
  foreach(src ${TOPSPIN_CORE_GTESTS})
    topspin_add_gtest(${src} topspin_core)
  endforeach()

  # ROS-layer gtests (no master).
  set(TOPSPIN_ROS_GTESTS
  test/ros/test_bag_flaws.cpp
  test/ros/test_bag_trajectories.cpp
  test/ros/test_config_defaults.cpp
  test/ros/test_converters.cpp
  test/ros/test_markers.cpp
  test/ros/test_pan_tilt_params.cpp
  test/ros/test_prediction_reconfigure.cpp
  test/ros/test_setup_param.cpp
  test/ros/test_spin_estimation_params.cpp
  test/ros/test_stereo_params.cpp
  test/ros/test_tune_bag.cpp)
  foreach(src ${TOPSPIN_ROS_GTESTS})
    topspin_add_gtest(${src} topspin_ros)
  endforeach()

  # Tool and package gtests: the CLI's support code, the build lists, the install space.
  set(TOPSPIN_TOOL_GTESTS
  test/tools/test_build_lists.cpp
  test/tools/test_package_paths.cpp
  test/install/test_install_space.cpp)
  foreach(src ${TOPSPIN_TOOL_GTESTS})
    topspin_add_gtest(${src} topspin_tool_support)
  endforeach()
  # The install-space test installs this build (test/install/check_install.sh) and loads
  # the installed nodelets: everything installed must be built first.
  target_compile_definitions(topspin_test_install_space PRIVATE
    TOPSPIN_BUILD_DIR="${CMAKE_BINARY_DIR}" TOPSPIN_DEVEL_DIR="${CATKIN_DEVEL_PREFIX}")
  add_dependencies(topspin_test_install_space topspin_nodelets ${TOPSPIN_NODE_TARGETS}
    ${PROJECT_NAME}_generate_messages ${PROJECT_NAME}_gencfg)

  # rostest nodes: test/rostest/NAME.cpp -> program topspin_NAME (the .test files run it).
  set(TOPSPIN_ROSTEST_NODES
  test/rostest/node_pan_tilt_tracking.cpp
  test/rostest/node_spin_estimation.cpp
  test/rostest/node_stereo_triangulation.cpp)
  foreach(src ${TOPSPIN_ROSTEST_NODES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(topspin_${name} EXCLUDE_FROM_ALL ${src})
    target_link_libraries(topspin_${name} topspin_ros ${GTEST_LIBRARIES})
    target_compile_options(topspin_${name} PRIVATE ${TOPSPIN_WARNINGS})
    add_dependencies(tests topspin_${name})
  endforeach()

  # rostests.
  set(TOPSPIN_ROSTESTS
  test/rostest/bad_input.test
  test/rostest/demo_images.test
  test/rostest/hostile_ros.test
  test/rostest/manager_respawn.test
  test/rostest/nodes.test
  test/rostest/pan_tilt_tracking.test
  test/rostest/pipeline_e2e.test
  test/rostest/pipeline_e2e_given_spin.test
  test/rostest/playback_bench.test
  test/rostest/record_playback.test
  test/rostest/return_planner.test
  test/rostest/robot_pipeline.test
  test/rostest/rviz_screenshot.test
  test/rostest/services.test
  test/rostest/setup_param.test
  test/rostest/sim_render_bad_params.test
  test/rostest/sim_return.test
  test/rostest/sim_time.test
  test/rostest/spin_estimation.test
  test/rostest/stereo_triangulation.test
  test/rostest/stereo_triangulation_approx.test)
  foreach(t ${TOPSPIN_ROSTESTS})
    add_rostest(${t})
  endforeach()
  # The parameter tables (docs/parameters.md, linked per nodelet from the README) agree with
  # config/*.yaml, cfg/Prediction.cfg and the
  # declarations in src/ros/ (test/docs/check_readme_params.py; no build needed).
  catkin_run_tests_target("docs" "check_readme_params" "docs-check_readme_params.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/docs/check_readme_params.py --xunit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/docs-check_readme_params.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # Every nodelet loader of launch/ and test/rostest/ runs under scripts/loader_guard (issue 17:
  # no bond; test/docs/check_loaders.py).
  catkin_run_tests_target("docs" "check_loaders" "docs-check_loaders.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/docs/check_loaders.py --xunit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/docs-check_loaders.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # The pipeline on two machines (issue 19): two network namespaces and a veth pair
  # (scripts/two_machines), 3 shots over 1 ms delay and 1 % loss, the targets asserted. Where
  # namespaces cannot be made (not root) it prints a SKIP line and reports a skipped case.
  catkin_run_tests_target("two_machines" "pipeline" "two_machines-pipeline.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/two_machines/check_two_machines.py --xunit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/two_machines-pipeline.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()
