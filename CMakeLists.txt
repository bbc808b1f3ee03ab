cmake_minimum_required(VERSION 3.0.2)
project(visual_servoing_tesse)

find_package(catkin REQUIRED COMPONENTS
  ackermann_msgs
  dynamic_reconfigure
  geometry_msgs
  message_generation
  nav_msgs
  sensor_msgs
  std_msgs
  visualization_msgs
)

catkin_python_setup()

# Sourcing the workspace puts the build's venv (if it is one) first on PATH.
get_filename_component(VST_PYTHON_BIN_DIR "${PYTHON_EXECUTABLE}" DIRECTORY)
catkin_add_env_hooks(50.${PROJECT_NAME}_venv SHELLS sh
  DIRECTORY ${PROJECT_SOURCE_DIR}/env-hooks)

add_message_files(FILES
  ConeObservation.msg
  LaneLine.msg
  cone_location.msg
  parking_error.msg
)

generate_messages(DEPENDENCIES std_msgs)

# dynamic_reconfigure runs the .cfg with the Python interpreter, so it need not be executable
# (an executable one would be offered by rosrun's TAB completion)
#catkin_lint: ignore_once script_not_executable
generate_dynamic_reconfigure_options(cfg/Parking.cfg)

catkin_package(CATKIN_DEPENDS
  ackermann_msgs
  dynamic_reconfigure
  geometry_msgs
  message_runtime
  nav_msgs
  sensor_msgs
  std_msgs
  visualization_msgs
)

# The nodes and tools a user runs: `rosrun visual_servoing_tesse <TAB>` lists exactly these.
# catkin writes a relay for each into the devel space's lib/visual_servoing_tesse/ whose
# interpreter is the one the workspace was built with (the project venv), so roslaunch and
# rosrun find OpenCV whatever `python3` is on the user's PATH. The source files are not
# executable (rosrun's completion lists every executable file below the package's source
# folder too, so each would show twice); run them through rosrun or .venv/bin/python.
catkin_install_python(PROGRAMS
  scripts/benchmark_cv.py
  scripts/benchmark_dashboard.py
  scripts/benchmark_latency.py
  scripts/benchmark_render.py
  scripts/check_tesse.py
  scripts/dashboard_node.py
  scripts/demo.py
  scripts/evaluate.py
  scripts/evaluate_perception.py
  scripts/image_republisher.py
  scripts/plot_errors.py
  scripts/teleop.py
  scripts/tesse_sim_node.py
  src/cone_detector.py
  src/drive_watchdog.py
  src/homography_node.py
  src/line_finder.py
  src/parking_controller.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The tools' first import (scripts/unsourced_hint.py: a hint instead of a traceback when run
# without ROS), beside their relays; not executable, so TAB completion does not offer it.
configure_file(scripts/unsourced_hint.py
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}/unsourced_hint.py COPYONLY)
install(FILES scripts/unsourced_hint.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Helpers that only launch files start: under share/visual_servoing_tesse/libexec/, which
# roslaunch and rosrun search (catkin's share folder) but rosrun's TAB completion does not in
# the devel space (it lists lib/visual_servoing_tesse/ and the source folder).
#catkin_lint: ignore_once wrong_bin_install_destination
catkin_install_python(PROGRAMS
  scripts/launch_note.py
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/libexec)

install(DIRECTORY cfg launch params rviz
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # test/ of the repo itself: catkin_ws's package folder (scripts/build_workspace.sh) links
  # every top-level entry but test/, so that roslaunch's TAB completion, which offers every
  # .launch and .test file below the package's source folder, offers the launch files only.
  get_filename_component(VST_TEST_DIR "${PROJECT_SOURCE_DIR}/package.xml" REALPATH)
  get_filename_component(VST_TEST_DIR "${VST_TEST_DIR}" DIRECTORY)
  set(VST_TEST_DIR "${VST_TEST_DIR}/test")
  # The test nodes the rostest files start (test/*_node.py, not the pytest files): devel-space
  # relays under share/visual_servoing_tesse/test_nodes/ (found by roslaunch, out of rosrun's
  # TAB completion), nothing installed: an install space holds what a user runs.
  file(GLOB TEST_NODES CONFIGURE_DEPENDS RELATIVE ${VST_TEST_DIR} ${VST_TEST_DIR}/*_node.py)
  list(FILTER TEST_NODES EXCLUDE REGEX "^test_")
  foreach(NODE_NAME ${TEST_NODES})
    set(PYTHON_SCRIPT ${VST_TEST_DIR}/${NODE_NAME})
    atomic_configure_file(${catkin_EXTRAS_DIR}/templates/script.py.in
      ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/test_nodes/${NODE_NAME} @ONLY)
  endforeach()
  # The rostest files: links under share/visual_servoing_tesse/rostests/, where
  # `rostest visual_servoing_tesse X.test` finds them (catkin's share folder)
  set(VST_ROSTEST_LINKS ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/rostests)
  file(MAKE_DIRECTORY ${VST_ROSTEST_LINKS})
  file(GLOB ROSTESTS CONFIGURE_DEPENDS RELATIVE ${VST_TEST_DIR} ${VST_TEST_DIR}/*.test)
  foreach(T ${ROSTESTS})
    file(CREATE_LINK ${VST_TEST_DIR}/${T} ${VST_ROSTEST_LINKS}/${T} SYMBOLIC)
    add_rostest(${VST_TEST_DIR}/${T})
  endforeach()
endif()
