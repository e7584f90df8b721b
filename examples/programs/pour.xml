<?xml version="1.0" encoding="UTF-8"?>
<PROGRAM name="pour" version="1">
  <DOC>Pour milk; the executor plans how to get the milk first (FETCH_MILK from POUR_MILK).</DOC>
  <STATE>(at office)</STATE>
  <BODY start="pour">
    <NODE id="pour" behavior="POUR_MILK"/>
  </BODY>
</PROGRAM>
