<?xml version="1.0" encoding="UTF-8"?>
<BEHAVIORS name="manipulation" version="1">
  <TYPES>
    <TYPE name="place" parent="object"/>
    <TYPE name="item" parent="object"/>
    <TYPE name="bin" parent="place"/>
  </TYPES>
  <CONSTANTS>
    <CONSTANT name="table" type="place"/>
    <CONSTANT name="door" type="place"/>
    <CONSTANT name="left_bin" type="bin"/>
    <CONSTANT name="right_bin" type="bin"/>
  </CONSTANTS>
  <PREDICATES>
    <PREDICATE name="at">
      <VARIABLES>p - place</VARIABLES>
    </PREDICATE>
    <PREDICATE name="on_table">
      <VARIABLES>x - item</VARIABLES>
    </PREDICATE>
    <PREDICATE name="located">
      <VARIABLES>x - item</VARIABLES>
    </PREDICATE>
    <PREDICATE name="in_bin">
      <VARIABLES>x - item b - bin</VARIABLES>
    </PREDICATE>
  </PREDICATES>
  <BEHAVIOR name="PICK_AND_PLACE" cost="1.0">
    <DOC>Fig. 2's pick-and-place: to the grasp, servo onto the object, grasp, carry, release.</DOC>
    <BODY start="approach">
      <OUTPUT name="released" type="Text" from="release.released"/>
      <NODE id="approach" primitive="MOVE_ARM"/>
      <NODE id="servo" primitive="VISUAL_SERVO"/>
      <NODE id="descend" primitive="MOVE_ARM">
        <VALUE port="relative">true</VALUE>
      </NODE>
      <NODE id="grasp" primitive="CLOSE_GRIPPER"/>
      <NODE id="carry" primitive="MOVE_ARM"/>
      <NODE id="release" primitive="RELEASE_OBJECT"/>
      <NEXT from="approach" to="servo"/>
      <NEXT from="servo" to="descend"/>
      <NEXT from="descend" to="grasp"/>
      <NEXT from="grasp" to="carry"/>
      <NEXT from="carry" to="release"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="SORT" cost="1.0">
    <DOC>Fig. 2's sorting: look at the object in front of the robot; the trained object goes to one place, any other to the other.</DOC>
    <BODY start="open">
      <OUTPUT name="found" type="Bool" from="recognise.found"/>
      <OUTPUT name="inliers" type="Number" from="recognise.inliers"/>
      <NODE id="open" primitive="OPEN_GRIPPER"/>
      <NODE id="ready" primitive="MOVE_ARM"/>
      <NODE id="look" primitive="MOVE_CAMERA"/>
      <NODE id="capture" primitive="CAPTURE_IMAGE"/>
      <NODE id="recognise" primitive="OBJECT_RECOGNITION">
        <WIRE port="image" from="capture.image"/>
      </NODE>
      <NODE id="if" control="branch">
        <WIRE port="condition" from="recognise.found"/>
      </NODE>
      <NODE id="left" behavior="PICK_AND_PLACE"/>
      <NODE id="right" behavior="PICK_AND_PLACE"/>
      <NEXT from="open" to="ready"/>
      <NEXT from="ready" to="look"/>
      <NEXT from="look" to="capture"/>
      <NEXT from="capture" to="recognise"/>
      <NEXT from="recognise" to="if"/>
      <NEXT from="if" to="left" when="true"/>
      <NEXT from="if" to="right" when="false"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="STATUS_CHECK" cost="1.0">
    <DOC>Drive to where the fixture can be seen, look at it, and say which of two taught views the scene is most like (door open or closed, button lit or not).</DOC>
    <BODY start="go">
      <OUTPUT name="status" type="Text" from="decide.label"/>
      <OUTPUT name="margin" type="Number" from="decide.margin"/>
      <NODE id="go" primitive="MOVE_TO"/>
      <NODE id="look" primitive="MOVE_CAMERA"/>
      <NODE id="capture" primitive="CAPTURE_IMAGE"/>
      <NODE id="first" primitive="IMAGE_SIMILARITY">
        <WIRE port="image" from="capture.image"/>
      </NODE>
      <NODE id="second" primitive="IMAGE_SIMILARITY">
        <WIRE port="image" from="capture.image"/>
      </NODE>
      <NODE id="decide" primitive="MOST_SIMILAR">
        <WIRE port="a" from="first.similarity"/>
        <WIRE port="b" from="second.similarity"/>
        <VALUE port="label_a">open</VALUE>
        <VALUE port="label_b">closed</VALUE>
      </NODE>
      <NEXT from="go" to="look"/>
      <NEXT from="look" to="capture"/>
      <NEXT from="capture" to="first"/>
      <NEXT from="first" to="second"/>
      <NEXT from="second" to="decide"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="GO_TO_TABLE" cost="1.0">
    <DOC>Drive the base back in front of the work table (a MOVE_TO taught by driving there).</DOC>
    <VARIABLES>from - place</VARIABLES>
    <PRECOND>at<VARIABLES>from</VARIABLES></PRECOND>
    <EFFECT>!at<VARIABLES>from</VARIABLES></EFFECT>
    <EFFECT>at<VARIABLES>table</VARIABLES></EFFECT>
    <BODY start="drive">
      <NODE id="drive" primitive="MOVE_TO"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="FIND_OBJECT" cost="1.0">
    <DOC>Look at the table and locate the object on it (LOCATE_OBJECT on the head camera).</DOC>
    <VARIABLES>x - item</VARIABLES>
    <PRECOND>at<VARIABLES>table</VARIABLES></PRECOND>
    <PRECOND>on_table<VARIABLES>x</VARIABLES></PRECOND>
    <EFFECT>located<VARIABLES>x</VARIABLES></EFFECT>
    <BODY start="look">
      <OUTPUT name="position" type="Pose" from="locate.position"/>
      <NODE id="look" primitive="MOVE_CAMERA"/>
      <NODE id="capture" primitive="CAPTURE_IMAGE"/>
      <NODE id="locate" primitive="LOCATE_OBJECT">
        <WIRE port="image" from="capture.image"/>
      </NODE>
      <NEXT from="look" to="capture"/>
      <NEXT from="capture" to="locate"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="PUT_IN_RIGHT_BIN" cost="1.0">
    <DOC>Pick the located object up and put it into the right bin (a trained PICK_AND_PLACE).</DOC>
    <VARIABLES>x - item</VARIABLES>
    <PRECOND>at<VARIABLES>table</VARIABLES></PRECOND>
    <PRECOND>located<VARIABLES>x</VARIABLES></PRECOND>
    <EFFECT>!on_table<VARIABLES>x</VARIABLES></EFFECT>
    <EFFECT>!located<VARIABLES>x</VARIABLES></EFFECT>
    <EFFECT>in_bin<VARIABLES>x right_bin</VARIABLES></EFFECT>
    <BODY start="open">
      <NODE id="open" primitive="OPEN_GRIPPER"/>
      <NODE id="place" behavior="PICK_AND_PLACE"/>
      <NEXT from="open" to="place"/>
    </BODY>
  </BEHAVIOR>
  <BEHAVIOR name="PUT_IN_LEFT_BIN" cost="1.0">
    <DOC>Pick the located object up and put it into the left bin (a trained PICK_AND_PLACE).</DOC>
    <VARIABLES>x - item</VARIABLES>
    <PRECOND>at<VARIABLES>table</VARIABLES></PRECOND>
    <PRECOND>located<VARIABLES>x</VARIABLES></PRECOND>
    <EFFECT>!on_table<VARIABLES>x</VARIABLES></EFFECT>
    <EFFECT>!located<VARIABLES>x</VARIABLES></EFFECT>
    <EFFECT>in_bin<VARIABLES>x left_bin</VARIABLES></EFFECT>
    <BODY start="open">
      <NODE id="open" primitive="OPEN_GRIPPER"/>
      <NODE id="place" behavior="PICK_AND_PLACE"/>
      <NEXT from="open" to="place"/>
    </BODY>
  </BEHAVIOR>
</BEHAVIORS>
