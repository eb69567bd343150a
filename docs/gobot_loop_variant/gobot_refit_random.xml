<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <Fallback>
          <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
          <Sequence>
            <InfantActivity_MovingAway name="(infant-activity moving-away)" />
            <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
            <InfantWalking name="(infant-walking)" />
          </Sequence>
          <Sequence>
            <InfantActivity_Stationary name="(infant-activity stationary)" />
            <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
            <Inverter>
              <InfantWalking name="(infant-walking)" />
            </Inverter>
          </Sequence>
        </Fallback>
        <FollowSounds name="(follow-sounds)" />
      </Sequence>
      <Sequence>
        <Fallback>
          <InfantActivity_Stationary name="(infant-activity stationary)" />
          <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
          <InfantWalking name="(infant-walking)" />
        </Fallback>
        <Follow name="(follow)" />
      </Sequence>
      <Bubbles name="(bubbles)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Bubbles" />
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_Stationary" />
    <Condition ID="InfantRobotDistance_SocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Condition ID="InfantWalking" />
  </TreeNodesModel>
</root>
