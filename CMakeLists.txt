cmake_minimum_required(VERSION 3.0.2)
project(visual_servoing_tesse)

find_package(catkin REQUIRED COMPONENTS
  message_generation
  std_msgs
  geometry_msgs
  sensor_msgs
  nav_msgs
  visualization_msgs
  ackermann_msgs
  dynamic_reconfigure
)

catkin_python_setup()

# Sourcing the workspace puts the build's venv (if it is one) first on PATH.
get_filename_component(VST_PYTHON_BIN_DIR "${PYTHON_EXECUTABLE}" DIRECTORY)
catkin_add_env_hooks(50.visual_servoing_tesse_venv SHELLS sh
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
  message_runtime
  std_msgs
  geometry_msgs
  sensor_msgs
  nav_msgs
  visualization_msgs
  ackermann_msgs
  dynamic_reconfigure
)

# Node and tool scripts. catkin also writes relays for them into the devel space whose
# interpreter is the one the workspace was built with (the project venv), so roslaunch and
# rosrun find OpenCV whatever `python3` is on the user's PATH.
file(GLOB NODE_SCRIPTS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} src/*.py scripts/*.py)
catkin_install_python(PROGRAMS ${NODE_SCRIPTS}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch params rviz cfg
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB TEST_NODES CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} test/*_node.py)
  if(TEST_NODES)
    catkin_install_python(PROGRAMS ${TEST_NODES}
      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  endif()
  file(GLOB ROSTESTS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} test/*.test)
  foreach(T ${ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()
