<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Gobot">
  <BehaviorTree ID="Gobot">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Lights name="(lights)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <BubblesLightsSounds name="(bubbles-lights-sounds)" />
      </Sequence>
      <KeepAway name="(keep-away)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="BubblesLightsSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Action ID="KeepAway" />
    <Action ID="Lights" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>
