# Sanitizer build (issue 20 "Also"): a subset of the core and its gtests built with
# -fsanitize=address,undefined in a workspace of its own (scripts/sanitize, scripts/test
# --sanitize). Plain CMake, no catkin: the core needs no ROS. Any sanitizer report fails the
# test (halt_on_error, no recovery).
cmake_minimum_required(VERSION 3.10)
project(topspin_sanitize CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)

get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
# short: io, physics (flight and rebound laws, racket), bounce detection and rebound learning
# (CI); all: + the estimators.
set(TOPSPIN_SANITIZE_SET short CACHE STRING "short | all")

set(SAN_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
  -Wall -Wextra -Werror)
set(CORE_SOURCES
  src/core/io/input_flaws.cpp src/core/io/number_list.cpp src/core/io/numeric_table.cpp
  src/core/io/output_guard.cpp src/core/io/trajectory_csv.cpp
  src/core/physics/flight_law.cpp src/core/physics/flight_model.cpp src/core/physics/model.cpp
  src/core/physics/propagator.cpp src/core/physics/event_locator.cpp src/core/physics/setup.cpp
  src/core/estimation/bounce_detector.cpp src/core/physics/racket.cpp
  src/core/estimation/rebound_learner.cpp src/core/physics/rebound_law.cpp
  src/core/tune/spin_prior.cpp)
set(TESTS test_io_csv test_flawed_rows test_output_guard test_fuzz_readers test_model_yaml
  test_physics_flight test_propagator_events test_rebound test_rebound_learner test_racket)
if(TOPSPIN_SANITIZE_SET STREQUAL "all")
  list(APPEND CORE_SOURCES
    src/core/estimation/bounce_hypothesis.cpp src/core/estimation/cramer_rao.cpp
    src/core/estimation/ekf.cpp src/core/estimation/ekf_step.cpp
    src/core/estimation/estimate.cpp src/core/estimation/flight_dynamics.cpp
    src/core/estimation/methods.cpp src/core/estimation/nakashima.cpp
    src/core/estimation/nelder_mead.cpp src/core/estimation/polynomial_fit.cpp
    src/core/estimation/predictor.cpp src/core/estimation/trajectory_fit.cpp
    src/core/estimation/window_flow.cpp)
  list(APPEND TESTS test_ekf test_trajectory_estimators test_window_flow test_cramer_rao)
endif()
list(TRANSFORM CORE_SOURCES PREPEND ${ROOT}/)

add_library(topspin_core_san STATIC ${CORE_SOURCES})
target_include_directories(topspin_core_san PUBLIC ${ROOT}/include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(topspin_core_san PUBLIC Ceres::ceres yaml-cpp)
target_compile_options(topspin_core_san PUBLIC ${SAN_FLAGS})
target_link_options(topspin_core_san PUBLIC -fsanitize=address,undefined)

enable_testing()
foreach(t ${TESTS})
  add_executable(${t} ${ROOT}/test/core/${t}.cpp)
  target_link_libraries(${t} topspin_core_san GTest::GTest GTest::Main pthread)
  # The CLI cases of these tests need the catkin build's tool: they are filtered out here.
  target_compile_definitions(${t} PRIVATE TOPSPIN_SOURCE_DIR="${ROOT}" TOPSPIN_TOOL="false")
  add_test(NAME ${t} COMMAND ${t} WORKING_DIRECTORY ${ROOT})
endforeach()
