teleop_add_gtest(test_pseudo_inverse SOURCES test_pseudo_inverse.cpp LIBS teleop::model teleop::test_alloc)
teleop_add_gtest(test_model_properties SOURCES test_model_properties.cpp LIBS teleop::model teleop::test_alloc)
teleop_add_gtest(test_elbow SOURCES test_elbow.cpp LIBS teleop::model)
teleop_add_gtest(test_spatial_pcc SOURCES test_spatial_pcc.cpp LIBS teleop::model)
