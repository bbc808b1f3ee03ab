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

# Node and tool scripts. catkin also writes relays for them into the devel space whose
# interpreter is the one the workspace was built with (the project venv), so roslaunch and
# rosrun find OpenCV whatever `python3` is on the user's PATH.
catkin_install_python(PROGRAMS
  scripts/bad_arg.py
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
  scripts/launch_note.py
  scripts/plot_errors.py
  scripts/teleop.py
  scripts/tesse_sim_node.py
  src/cone_detector.py
  src/drive_watchdog.py
  src/homography_node.py
  src/line_finder.py
  src/parking_controller.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY cfg launch params rviz
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # rostest files and the test nodes they start (test/*_node.py, not the pytest files)
  file(GLOB TEST_NODES CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} test/*_node.py)
  list(FILTER TEST_NODES EXCLUDE REGEX "^test/test_")
  if(TEST_NODES)
    catkin_install_python(PROGRAMS "${TEST_NODES}"
      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  endif()
  file(GLOB ROSTESTS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} test/*.test)
  foreach(T ${ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()
