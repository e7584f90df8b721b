"""From demonstrations to behavior: segmentation by preconditions and fusion-weight estimation."""
