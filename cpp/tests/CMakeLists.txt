# One test program per header; each exits non-zero on the first failed check.
foreach(test_name testGPutils testGaussianProcessPriorLinear testSignedDistanceField testPlanarSDF testRobotModel testFactors testSelfCollisionArm testFclWorld testCorrectedLevenbergMarquardtOptimizer testGpmp2Compat testISAM2TrajOptimizer testMobile testMobilePlanner)
  add_executable(${test_name} ${test_name}.cpp)
  target_link_libraries(${test_name} PRIVATE clamp::factors)
  add_test(NAME ${test_name} COMMAND ${test_name})
endforeach()

# A C++ program outside this tree builds against the installed package (examples/cpp/).
add_test(NAME installed_package_builds_a_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/cpp/build-against-install.sh
          ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/consumer-test)
