foreach(t sensor_calibration_test robot_calibration_test calibration_file_test)
    pickcell_add_test(${t}.cpp pickcell_calibration)
endforeach()
