<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Gobot">
  <BehaviorTree ID="Gobot">
    <Fallback>
      <Sequence>
        <Inverter>
          <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        </Inverter>
        <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
        <KeepAway name="(keep-away)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <BubblesLightsSounds name="(bubbles-lights-sounds)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <KeepAwayBubbles name="(keep-away-bubbles)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="BubblesLightsSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantRobotDistance_SocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Action ID="KeepAway" />
    <Action ID="KeepAwayBubbles" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>
