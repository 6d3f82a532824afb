cmake_minimum_required(VERSION 3.16)
project(cbf_teleop CXX)

# Two ways to build this directory:
#  * as a catkin package (the default): the core, the ROS wrapper, the nodes, gtests and rostests;
#  * with -DCBF_TELEOP_CORE_ONLY=ON as a plain CMake project: only the ROS-free core, its gtests
#    (run with ctest) and its benchmarks. No ROS package is looked for.
option(CBF_TELEOP_CORE_ONLY "Build only the ROS-free core, its tests and benchmarks" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

# Sanitizer and fuzzing builds (scripts/ci/test_sanitized.sh; doc/testing.md, "Sanitizers and fuzzers").
# Both are off by default and change every target of this directory.
option(CBF_TELEOP_SANITIZE "Build everything with AddressSanitizer and UBSan (-O1 -g)" OFF)
option(CBF_TELEOP_FUZZ "Also build the libFuzzer targets of test/fuzz (clang only)" OFF)
if(CBF_TELEOP_SANITIZE OR CBF_TELEOP_FUZZ)
  add_compile_options(-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CBF_TELEOP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CBF_TELEOP_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Coverage for libFuzzer in every library; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# ---------------------------------------------------------------------------------------------
# Three ROS-free libraries, std + Eigen only, each on the one before it and never the other way
# (scripts/test.sh checks the #includes):
#  * cbf_teleop_core (src/core): what flies, what the node needs to turn a pose and a gamepad into
#    a command;
#  * cbf_teleop_analysis (src/analysis): what a flight came to (closest approaches, eq. (21) per
#    channel) and vehicle identification, for the replay tool, the node's reports and the harness;
#  * cbf_teleop_sim (src/sim): the harness that judges the flight code: simulator, pilots, the
#    lock-step closed loop, perturbations, falsifier, envelope.
# Their targets get Eigen's include path and this package's include/ directory, never catkin's.
# Debian installs ROS headers under /usr/include, which the compiler searches anyway, so
# scripts/test.sh checks their #includes as well.
# ---------------------------------------------------------------------------------------------
function(cbf_teleop_add_core_library name folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(${name} ${sources})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
  target_link_libraries(${name} PUBLIC Eigen3::Eigen ${ARGN})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
cbf_teleop_add_core_library(cbf_teleop_core core)
cbf_teleop_add_core_library(cbf_teleop_analysis analysis cbf_teleop_core)
cbf_teleop_add_core_library(cbf_teleop_sim sim cbf_teleop_analysis)
# The training log (src/training): practice rounds into SQLite on a writer thread of its own, and
# the haptic cue. ROS-free too (std + SQLite), on the analysis.
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
cbf_teleop_add_core_library(cbf_teleop_training training cbf_teleop_analysis SQLite::SQLite3
                            Threads::Threads)
set(CBF_TELEOP_CORE_LIBRARIES cbf_teleop_core cbf_teleop_analysis cbf_teleop_sim
                              cbf_teleop_training)
# test/training flies simulated rounds into the log.
add_library(cbf_teleop_training_test_deps INTERFACE)
target_link_libraries(cbf_teleop_training_test_deps INTERFACE cbf_teleop_training cbf_teleop_sim)

# The gtests of each library: test/core links the flight code alone; test/analysis and test/sim
# link the harness (the analysis is tested on flights the simulator makes). test/support holds
# the fixtures they share.
set(CBF_TELEOP_CORE_TEST_DIRS core:cbf_teleop_core analysis:cbf_teleop_sim sim:cbf_teleop_sim
                              training:cbf_teleop_training_test_deps)
file(GLOB CBF_TELEOP_BENCHMARKS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)

# test_qp once more for each of the QP's other kernels: the SSE2 passes (what an x86-64 CPU without
# AVX2 runs) and the scalar ones (every other architecture). The library picks AVX2 at run time
# wherever the CPU has it, so without these two the other kernels would go untested here.
# Each test is test_qp.cpp with qp.cpp compiled in under the kernel's switch.
function(cbf_teleop_add_qp_kernel_tests catkin)
  foreach(variant "sse2;CBF_TELEOP_QP_NO_AVX2" "scalar;CBF_TELEOP_QP_NO_SIMD")
    list(GET variant 0 kernel)
    list(GET variant 1 definition)
    set(name test_qp_${kernel})
    set(sources ${PROJECT_SOURCE_DIR}/test/core/test_qp.cpp ${PROJECT_SOURCE_DIR}/src/core/qp.cpp)
    if(catkin)
      catkin_add_gtest(${name} ${sources})
      target_link_libraries(${name} gtest_main)
    else()
      add_executable(${name} ${sources})
      target_link_libraries(${name} GTest::gtest_main)
      add_test(NAME ${name} COMMAND ${name})
    endif()
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include
                                               ${PROJECT_SOURCE_DIR}/test/support)
    target_link_libraries(${name} Eigen3::Eigen)
    target_compile_definitions(${name} PRIVATE ${definition})
  endforeach()
endfunction()

# One libFuzzer executable per test/fuzz/<name>.cpp, linked to `library`.
function(cbf_teleop_add_fuzzers library)
  if(NOT CBF_TELEOP_FUZZ)
    return()
  endif()
  foreach(name ${ARGN})
    add_executable(${name} ${PROJECT_SOURCE_DIR}/test/fuzz/${name}.cpp)
    target_link_libraries(${name} ${library})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${name} PRIVATE CBF_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endfunction()

find_package(benchmark QUIET)
function(cbf_teleop_add_benchmarks)
  if(NOT benchmark_FOUND)
    message(STATUS "Google Benchmark not found: benchmarks are not built")
    return()
  endif()
  foreach(src ${CBF_TELEOP_BENCHMARKS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} cbf_teleop_sim benchmark::benchmark)
  endforeach()
endfunction()

# One gtest per test/<dir>/test_*.cpp, linked to that folder's library.
function(cbf_teleop_add_core_tests catkin)
  foreach(entry ${CBF_TELEOP_CORE_TEST_DIRS})
    string(REGEX REPLACE ":.*" "" dir "${entry}")
    string(REGEX REPLACE ".*:" "" library "${entry}")
    file(GLOB tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/${dir}/test_*.cpp)
    foreach(src ${tests})
      get_filename_component(name ${src} NAME_WE)
      if(catkin)
        catkin_add_gtest(${name} ${src})
        target_link_libraries(${name} ${library} gtest_main)
      else()
        add_executable(${name} ${src})
        target_link_libraries(${name} ${library} GTest::gtest_main)
        add_test(NAME ${name} COMMAND ${name})
      endif()
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/support)
      target_compile_definitions(${name} PRIVATE CBF_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    endforeach()
  endforeach()
endfunction()

if(CBF_TELEOP_CORE_ONLY)
  enable_testing()
  find_package(GTest REQUIRED)
  cbf_teleop_add_core_tests(FALSE)
  cbf_teleop_add_qp_kernel_tests(FALSE)
  cbf_teleop_add_benchmarks()
  cbf_teleop_add_fuzzers(cbf_teleop_core fuzz_qp fuzz_joystick_map)
  return()
endif()

# ---------------------------------------------------------------------------------------------
# Catkin package: ROS wrapper, nodes, tools, messages.
# ---------------------------------------------------------------------------------------------
set(CBF_TELEOP_ROS_DEPS
  roscpp rosbag std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs rosgraph_msgs visualization_msgs
  diagnostic_msgs diagnostic_updater tf2 tf2_ros topic_tools message_runtime)
find_package(catkin REQUIRED COMPONENTS
  roscpp rosbag std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs rosgraph_msgs visualization_msgs
  diagnostic_msgs diagnostic_updater tf2 tf2_ros topic_tools message_generation)

find_package(yaml-cpp REQUIRED)
# The replay walks a bag's compressed chunks itself before rosbag reads them (bag_structure.h).
find_package(BZip2 REQUIRED)
find_package(roslz4 REQUIRED)

add_message_files(DIRECTORY msg FILES ConstraintState.msg RectifierStatus.msg SimStatus.msg)
add_service_files(DIRECTORY srv FILES UpdateParams.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${CBF_TELEOP_CORE_LIBRARIES} cbf_teleop_wrapper_flight cbf_teleop_wrapper_sim
            cbf_teleop_wrapper_replay
  CATKIN_DEPENDS ${CBF_TELEOP_ROS_DEPS}
  DEPENDS EIGEN3)

set_target_properties(${CBF_TELEOP_CORE_LIBRARIES} PROPERTIES
  ARCHIVE_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_LIB_DESTINATION})

# Three ROS wrapper libraries, as the ROS-free ones: each on the one before it and never the other
# way (scripts/test.sh checks the #includes and what rectifier_node links). Their sources are every
# .cpp under the folder, config/ included:
#  * cbf_teleop_wrapper_flight (src/wrapper/flight): what the flight nodes need: message
#    conversions, the rectifier node, markers, the joystick reader, the gamepad's force feedback,
#    and in config/ the reading of YAML and ROS parameters and the flight node's configuration,
#    the training log's included (the log itself is the ROS-free cbf_teleop_training);
#  * cbf_teleop_wrapper_sim (src/wrapper/sim): the simulator and pilot nodes, and in config/ their
#    configuration and the closed-loop tools', on the harness (cbf_teleop_sim);
#  * cbf_teleop_wrapper_replay (src/wrapper/replay): the offline replay of a bag and vehicle
#    identification from one, on the analysis.
function(cbf_teleop_add_wrapper_library name folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/wrapper/${folder}/*.cpp)
  add_library(${name} ${sources})
  target_include_directories(${name} PUBLIC include ${catkin_INCLUDE_DIRS})
  target_link_libraries(${name} ${ARGN})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
endfunction()
cbf_teleop_add_wrapper_library(cbf_teleop_wrapper_flight flight
                               cbf_teleop_core cbf_teleop_training yaml-cpp ${catkin_LIBRARIES})
cbf_teleop_add_wrapper_library(cbf_teleop_wrapper_sim sim
                               cbf_teleop_wrapper_flight cbf_teleop_sim)
cbf_teleop_add_wrapper_library(cbf_teleop_wrapper_replay replay
                               cbf_teleop_wrapper_flight cbf_teleop_analysis BZip2::BZip2
                               ${roslz4_LIBRARIES})
target_include_directories(cbf_teleop_wrapper_replay PRIVATE ${roslz4_INCLUDE_DIRS})

# One executable per src/nodes/<name>_main.cpp and src/tools/<name>_main.cpp, each a thin main(),
# linked to the wrapper library it needs: the flight nodes never link the simulator.
function(cbf_teleop_add_executables library)
  foreach(path ${ARGN})
    get_filename_component(name ${path} NAME)
    add_executable(${name} ${PROJECT_SOURCE_DIR}/src/${path}_main.cpp)
    target_link_libraries(${name} ${library})
    install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  endforeach()
endfunction()
cbf_teleop_add_executables(cbf_teleop_wrapper_flight nodes/rectifier_node nodes/joystick_node)
cbf_teleop_add_executables(cbf_teleop_wrapper_sim nodes/quadrotor_sim_node nodes/pilot_node
                           tools/falsify tools/envelope tools/error_budget)
cbf_teleop_add_executables(cbf_teleop_wrapper_replay tools/rectifier_replay tools/identify_vehicle)
# A main() in src/nodes or src/tools that is in none of the lists above would not be built.
file(GLOB CBF_TELEOP_MAINS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/nodes/*.cpp ${PROJECT_SOURCE_DIR}/src/tools/*.cpp)
foreach(src ${CBF_TELEOP_MAINS})
  get_filename_component(file ${src} NAME_WE)
  string(REGEX REPLACE "_main$" "" name ${file})
  if(name STREQUAL file OR NOT TARGET ${name})
    message(FATAL_ERROR "${src}: name it <executable>_main.cpp and add it to a "
                        "cbf_teleop_add_executables() list")
  endif()
endforeach()
# The closed-loop tools read the package's configuration files from here unless told otherwise.
foreach(tool falsify envelope error_budget)
  target_compile_definitions(${tool} PRIVATE CBF_TELEOP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
endforeach()

cbf_teleop_add_benchmarks()
cbf_teleop_add_fuzzers(cbf_teleop_core fuzz_qp fuzz_joystick_map)
cbf_teleop_add_fuzzers(cbf_teleop_wrapper_flight fuzz_js_event fuzz_config)
cbf_teleop_add_fuzzers(cbf_teleop_wrapper_replay fuzz_bag fuzz_message_definition)
# The bare relay bench/node_latency.py measures rectifier_node against (a Twist per pose).
add_executable(bench_relay_node bench/relay_node.cpp)
target_include_directories(bench_relay_node PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(bench_relay_node ${catkin_LIBRARIES})

install(TARGETS ${CBF_TELEOP_CORE_LIBRARIES}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The tools users run (scripts/*.py); what CI and the tests run is in scripts/ci and not installed.
file(GLOB CBF_TELEOP_SCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/*.py)
if(CBF_TELEOP_SCRIPTS)
  catkin_install_python(PROGRAMS ${CBF_TELEOP_SCRIPTS}
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

if(CATKIN_ENABLE_TESTING)
  cbf_teleop_add_core_tests(TRUE)
  cbf_teleop_add_qp_kernel_tests(TRUE)
  # One gtest per test/wrapper/<dir>/test_*.cpp, linked to that folder's wrapper library (the
  # replay's tests record their bags from simulated flights).
  foreach(entry flight:cbf_teleop_wrapper_flight sim:cbf_teleop_wrapper_sim
                replay:cbf_teleop_wrapper_replay,cbf_teleop_sim)
    string(REGEX REPLACE ":.*" "" dir "${entry}")
    string(REGEX REPLACE ".*:" "" libraries "${entry}")
    string(REPLACE "," ";" libraries "${libraries}")
    file(GLOB tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/wrapper/${dir}/test_*.cpp)
    foreach(src ${tests})
      get_filename_component(name ${src} NAME_WE)
      catkin_add_gtest(${name} ${src})
      target_link_libraries(${name} ${libraries} gtest_main)
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/support)
      target_compile_definitions(${name} PRIVATE CBF_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    endforeach()
  endforeach()
  # The training scripts' own tests (pytest from Debian's python3-pytest; no cache in the tree).
  catkin_run_tests_target("pytest" "training" "pytest-training.xml"
    COMMAND "${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/python --junit-xml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-training.xml")
  find_package(rostest REQUIRED)
  # Every test/ros/*.test but the closed loop's, which runs once per scenario and pilot below. The
  # nodes those tests start besides the package's own (stand-ins of crazyflie_server and joy) are
  # in test/ros/standins/.
  file(GLOB CBF_TELEOP_ROSTESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros/*.test)
  foreach(t ${CBF_TELEOP_ROSTESTS})
    get_filename_component(name ${t} NAME_WE)
    if(NOT name STREQUAL "sim_closed_loop")
      add_rostest(test/ros/${name}.test)
    endif()
  endforeach()
  # The closed loop through ROS: every scenario with every scripted pilot.
  foreach(scenario box tube obstacle)
    foreach(pilot wall_pusher novice circler rammer expert)
      add_rostest(test/ros/sim_closed_loop.test ARGS scenario:=${scenario} pilot:=${pilot})
    endforeach()
  endforeach()
  add_rostest(test/ros/sim_closed_loop.test
              ARGS scenario:=box pilot:=circler duration_s:=20 rectifier_late_s:=4)
endif()
