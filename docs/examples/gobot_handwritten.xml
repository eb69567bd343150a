<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="Engage">
    <Sequence>
      <Script code="volume := 0.8; engaged := false"/>
      <Fallback>
        <Sequence name="follow a child who leaves">
          <ChildMovingAway name="(infant-activity moving-away)"/>
          <FollowWithSounds name="(follow-sounds)" volume="{volume}"/>
        </Sequence>
        <Sequence name="play when close">
          <ChildClose name="(infant-robot-distance direct-social-interaction)"/>
          <PlaySounds name="(sounds)" volume="{volume}"/>
        </Sequence>
        <AttractWithEverything name="(bubbles-lights-sounds)" volume="{volume}"
                               _onSuccess="engaged := true"/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <Condition ID="ChildMovingAway" editable="true"/>
    <Condition ID="ChildClose" editable="true"/>
    <Action ID="FollowWithSounds" editable="true">
      <input_port name="volume" default="0.8">loudness, 0 to 1</input_port>
    </Action>
    <Action ID="PlaySounds" editable="true">
      <input_port name="volume" default="0.8"/>
    </Action>
    <Action ID="AttractWithEverything" editable="true">
      <input_port name="volume" default="0.8"/>
    </Action>
  </TreeNodesModel>
</root>
