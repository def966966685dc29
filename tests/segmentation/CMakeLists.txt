foreach(name convexity grid_bounds plate statistical_filter clustering selection restoration segment
        sick_blob)
    pickcell_add_test(${name}_test.cpp pickcell_segmentation)
endforeach()
