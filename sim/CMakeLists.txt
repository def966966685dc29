add_library(pickcell_sim
    mesh.cpp parts.cpp scene.cpp raytracer.cpp sensor.cpp render.cpp truth.cpp physics.cpp)
target_link_libraries(pickcell_sim
    PUBLIC pickcell_core embree Eigen3::Eigen
    PRIVATE PkgConfig::BULLET TBB::tbb yaml-cpp ${OpenCV_LIBS})
