"""Object learning from camera images: differencing segmentation, SIFT models, histograms."""
