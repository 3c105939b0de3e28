find_package(Threads REQUIRED)  # batch plans problems in parallel threads
add_executable(cellsat_plan cellsat_plan/main.cpp cellsat_plan/batch.cpp)
target_link_libraries(cellsat_plan PRIVATE cellsat::io CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
cellsat_options(cellsat_plan)
if(CELLSAT_INSTALL)
  install(TARGETS cellsat_plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
