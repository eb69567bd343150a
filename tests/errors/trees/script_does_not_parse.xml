<root BTCPP_format="4">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Script code="prompts := 0"/>
      <Script code="prompts := prompts + 1 &amp; 3"/>
    </Sequence>
  </BehaviorTree>
</root>
