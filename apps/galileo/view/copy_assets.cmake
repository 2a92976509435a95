# cmake -DSOURCE_DIR=apps/galileo/view -DNPM_DIR=BUILD/npm -DOUT_DIR=BUILD/share/galileo/viewer -P copy_assets.cmake
# The viewer's page, and three.js's module build and orbit controls when npm has installed
# them (scripts/setup does); galileo view says how to get them when they are missing.
configure_file(${SOURCE_DIR}/viewer.html ${OUT_DIR}/viewer.html COPYONLY)
set(three ${NPM_DIR}/node_modules/three)
if(EXISTS ${three}/build/three.module.min.js AND EXISTS ${three}/examples/jsm/controls/OrbitControls.js)
  configure_file(${three}/build/three.module.min.js ${OUT_DIR}/three.module.min.js COPYONLY)
  configure_file(${three}/examples/jsm/controls/OrbitControls.js ${OUT_DIR}/OrbitControls.js COPYONLY)
  configure_file(${three}/LICENSE ${OUT_DIR}/three.LICENSE COPYONLY)
else()
  message(STATUS "three.js not found in ${three}: galileo view needs it (scripts/setup installs it)")
endif()
