objrec_add_library(pipeline SRCS views.cc PUBLIC_LINK objrec_core objrec_io
                       objrec_segmentation objrec_recognizers)

    objrec_add_test(
        views_test SRCS views_test.cc LINK objrec_pipeline objrec_synth)
