<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Gobot">
  <BehaviorTree ID="Gobot">
    <Fallback>
      <Sequence>
        <Inverter>
          <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        </Inverter>
        <Inverter>
          <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        </Inverter>
        <Bubbles name="(bubbles)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Lights name="(lights)" />
      </Sequence>
      <Follow name="(follow)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Bubbles" />
    <Action ID="Follow" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Action ID="Lights" />
  </TreeNodesModel>
</root>
