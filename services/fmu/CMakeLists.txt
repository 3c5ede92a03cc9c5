# FMU participant: DDS-free FMI 2.0 importer (model/: archive, model description,
# instance, mapping checks), node (topic fields <-> FMU variables), thin main (aar-fmu).
# The example FMU (deploy/examples/fmu) is built with it: build/fmu/aar_sensor_law.fmu.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)

add_library(aar_fmu_model STATIC model/archive.cpp model/model_description.cpp model/instance.cpp model/binding.cpp)
target_include_directories(aar_fmu_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/model)
target_link_libraries(aar_fmu_model PUBLIC PkgConfig::LIBZIP PkgConfig::TINYXML2 ${CMAKE_DL_LIBS})

add_library(aar_fmu_node STATIC node.cpp fields.cpp)
target_include_directories(aar_fmu_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aar_fmu_node PUBLIC aar_common aar_fmu_model)

add_executable(aar_fmu main.cpp)
target_link_libraries(aar_fmu PRIVATE aar_fmu_node)
set_target_properties(aar_fmu PROPERTIES OUTPUT_NAME aar-fmu)

add_subdirectory(${AAR_SOURCE_DIR}/deploy/examples/fmu ${CMAKE_BINARY_DIR}/examples/fmu)
