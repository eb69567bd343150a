<?xml version="1.0" encoding="UTF-8"?>
<!-- The turn-taking game as a roboticist might write it by hand: take the robot's turn,
     call a child back who looks away, else prompt.  No TreeNodesModel: the world's
     registration says which leaves are conditions. -->
<root BTCPP_format="4" main_tree_to_execute="TurnTaking">
  <BehaviorTree ID="TurnTaking">
    <Fallback>
      <Sequence>
        <RobotsTurn name="(turn robot)"/>
        <TakeTurn name="(take-turn)"/>
      </Sequence>
      <Sequence>
        <ChildLooksAway name="(attention off-task)"/>
        <CallBack name="(call-back)"/>
      </Sequence>
      <Prompt name="(prompt)"/>
    </Fallback>
  </BehaviorTree>
</root>
