<?xml version="1.0" encoding="UTF-8"?>
<BEHAVIORS name="kitchen" version="1">
  <TYPES>
    <TYPE name="place" parent="object"/>
    <TYPE name="item" parent="object"/>
  </TYPES>
  <CONSTANTS>
    <CONSTANT name="office" type="place"/>
    <CONSTANT name="kitchen" type="place"/>
    <CONSTANT name="store" type="place"/>
    <CONSTANT name="milk" type="item"/>
  </CONSTANTS>
  <PREDICATES>
    <PREDICATE name="at">
      <VARIABLES>p - place</VARIABLES>
    </PREDICATE>
    <PREDICATE name="holding">
      <VARIABLES>x - item</VARIABLES>
    </PREDICATE>
    <PREDICATE name="poured"/>
  </PREDICATES>
  <BEHAVIOR name="GO_TO_KITCHEN" cost="1.0">
    <DOC>Drive to the kitchen (a MOVE_TO taught by driving there).</DOC>
    <VARIABLES>from - place</VARIABLES>
    <PRECOND>at<VARIABLES>from</VARIABLES></PRECOND>
    <EFFECT>!at<VARIABLES>from</VARIABLES></EFFECT>
    <EFFECT>at<VARIABLES>kitchen</VARIABLES></EFFECT>
    <BODY start="drive">
      <OUTPUT name="reached" type="Place" from="drive.reached"/>
      <NODE id="drive" primitive="MOVE_TO"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="GO_TO_STORE" cost="1.0">
    <DOC>Drive to the store room (a MOVE_TO taught by driving there).</DOC>
    <VARIABLES>from - place</VARIABLES>
    <PRECOND>at<VARIABLES>from</VARIABLES></PRECOND>
    <EFFECT>!at<VARIABLES>from</VARIABLES></EFFECT>
    <EFFECT>at<VARIABLES>store</VARIABLES></EFFECT>
    <BODY start="drive">
      <OUTPUT name="reached" type="Place" from="drive.reached"/>
      <NODE id="drive" primitive="MOVE_TO"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="FETCH_MILK_IN_KITCHEN" cost="1.0">
    <DOC>Take the milk from the kitchen fridge (the mobile base waits while it is handed over).</DOC>
    <PRECOND>at<VARIABLES>kitchen</VARIABLES></PRECOND>
    <EFFECT>holding<VARIABLES>milk</VARIABLES></EFFECT>
    <BODY start="hand-over">
      <NODE id="hand-over" primitive="WAIT">
        <VALUE port="seconds">1.0</VALUE>
      </NODE>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="FETCH_MILK_IN_STORE" cost="1.0">
    <DOC>Take the milk from the store room shelf (the mobile base waits while it is handed over).</DOC>
    <PRECOND>at<VARIABLES>store</VARIABLES></PRECOND>
    <EFFECT>holding<VARIABLES>milk</VARIABLES></EFFECT>
    <BODY start="hand-over">
      <NODE id="hand-over" primitive="WAIT">
        <VALUE port="seconds">1.0</VALUE>
      </NODE>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="POUR_MILK" cost="1.0">
    <DOC>Pour the milk that is held (the paper's example: its precondition is all it knows).</DOC>
    <PRECOND>holding<VARIABLES>milk</VARIABLES></PRECOND>
    <EFFECT>poured</EFFECT>
    <EFFECT>!holding<VARIABLES>milk</VARIABLES></EFFECT>
    <BODY start="pour">
      <NODE id="pour" primitive="WAIT">
        <VALUE port="seconds">2.0</VALUE>
      </NODE>
    </BODY>
  </BEHAVIOR>
</BEHAVIORS>
