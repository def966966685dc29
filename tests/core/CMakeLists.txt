foreach(t range_map_test recording_test import_test export_test)
    pickcell_add_test(${t}.cpp pickcell_core)
endforeach()
