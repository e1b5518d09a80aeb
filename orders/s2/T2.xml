<?xml version="1.0" encoding="UTF-8"?>
<!-- Paper Table II, scenario S2, truck T2: stops in delivery order; loaded last stop first. -->
<truck-order truck="Truck-2" id="S2-T2">
  <stop>
    <pallet type="A" count="1"/>
    <pallet type="B" count="1"/>
  </stop>
  <stop>
    <pallet type="A" count="1"/>
    <pallet type="C" count="2"/>
  </stop>
  <stop>
    <pallet type="A" count="1"/>
  </stop>
</truck-order>
