<?xml version="1.0" encoding="UTF-8"?>
<!-- Paper Table II, scenario S3, truck T1: stops in delivery order; loaded last stop first. -->
<truck-order truck="Truck-1" id="S3-T1">
  <stop>
    <pallet type="A" count="1"/>
    <pallet type="B" count="1"/>
    <pallet type="C" count="1"/>
  </stop>
  <stop>
    <pallet type="A" count="1"/>
    <pallet type="B" count="1"/>
  </stop>
  <stop>
    <pallet type="B" count="1"/>
  </stop>
</truck-order>
