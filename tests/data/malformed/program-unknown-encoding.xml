<?xml version="1.0" encoding="klingon-8"?>
<PROGRAM/>
